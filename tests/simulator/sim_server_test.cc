// The state server in-process: one in-memory bus (MemoryBus) shared by the server's bus and
// the test's "coordinator" bus, the server's loop driven from the test.
#include <gtest/gtest.h>
#include <unistd.h>

#include <chrono>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <functional>
#include <random>

#include "grtc/common/errors.h"
#include "grtc/messaging/bus.h"
#include "grtc/messaging/memory_bus.h"
#include "grtc/messaging/lcm_bus.h"
#include "grtc/messaging/channels.h"
#include "grtc/messaging/convert.h"
#include "grtc/planner/plan.h"
#include "grtc/sim_server/sim_server.h"

namespace grtc {
namespace {

namespace fs = std::filesystem;
using grtc_msgs::exec_request_t;
using grtc_msgs::exec_status_t;
using grtc_msgs::scene_t;
using grtc_msgs::world_state_t;
using sim_server::SimServer;
using sim_server::SimServerConfig;

const std::string kEasy = std::string(GRTC_SOURCE_DIR) + "/scenes/easy.xml";

/// A config changed by `edit` (designated initializers warn about the strings).
SimServerConfig config(const std::function<void(SimServerConfig&)>& edit) {
  SimServerConfig c;
  edit(c);
  return c;
}
SimServerConfig withStateFile(const std::string& path) {
  return config([&](SimServerConfig& c) { c.state_file = path; });
}

planner::Plan straightPlan(int controls = 2, double duration_s = 1.0) {
  planner::Plan p;
  for (int i = 0; i < controls; ++i) {
    p.controls.push_back({0.05, 0.0, 0.0});  // towards the shelf, nothing in the way for 0.1 m
    p.durations_s.push_back(duration_s);
  }
  return p;
}

// Into the shelf, then sideways into its right wall.
planner::Plan crashPlan() {
  planner::Plan p;
  p.controls = {{0.1, 0.0, 0.0}, {0.0, -0.1, 0.0}};
  p.durations_s = {2.0, 4.0};
  return p;
}

struct Event {
  enum Kind { kScene, kState, kStatus } kind;
  size_t index{};
};

class SimServerTest : public ::testing::Test {
 protected:
  void SetUp() override {
    lcm_ = std::make_shared<msg::MemoryBus>();
    server_bus_ = std::make_unique<msg::Bus>(lcm_, "sim-test");
    client_ = std::make_unique<msg::Bus>(lcm_, "coordinator-test");
    subs_.push_back(client_->subscribe<scene_t>(msg::channel::kScene, [this](const scene_t& m) {
      scenes_.push_back(m);
      events_.push_back({Event::kScene, scenes_.size() - 1});
    }));
    subs_.push_back(client_->subscribe<world_state_t>(msg::channel::kWorldState, [this](const world_state_t& m) {
      states_.push_back(m);
      events_.push_back({Event::kState, states_.size() - 1});
    }));
    subs_.push_back(client_->subscribe<exec_status_t>(msg::channel::kExecStatus, [this](const exec_status_t& m) {
      statuses_.push_back(m);
      events_.push_back({Event::kStatus, statuses_.size() - 1});
    }));
    dir_ = fs::temp_directory_path() / ("grtc_sim_server_test_" + std::to_string(getpid()));
    fs::create_directories(dir_);
  }
  void TearDown() override {
    server_.reset();
    server_bus_.reset();
    std::error_code ec;
    fs::remove_all(dir_, ec);
  }

  void startServer(SimServerConfig config = {}) {
    // A restarted process: a new server on a new bus over the same LCM.
    server_.reset();
    // (A sender id of its own: Bus drops a sender's seq going back to 1 as duplicates.)
    server_bus_ = std::make_unique<msg::Bus>(lcm_, "sim-test-" + std::to_string(++restarts_));
    server_ = std::make_unique<SimServer>(*server_bus_, sim_server::serveSceneFile(kEasy), config);
  }

  /// Drives the server's loop until `done` holds; false after `timeout_s`.
  bool pollUntil(const std::function<bool()>& done, double timeout_s = 5.0) {
    const auto end = std::chrono::steady_clock::now() + std::chrono::duration<double>(timeout_s);
    while (!done()) {
      if (std::chrono::steady_clock::now() > end) return false;
      server_->poll(5);
    }
    return true;
  }
  void pollFor(double s) { pollUntil([] { return false; }, s); }

  exec_request_t request(const std::string& exec_id, int64_t start_state_id, const planner::Plan& plan) {
    exec_request_t r{};
    r.session_id = "session-1";
    r.exec_id = exec_id;
    r.label = "test " + exec_id;
    r.start_state_id = start_state_id;
    msg::putPlan(plan, r);
    return r;
  }
  void send(exec_request_t r) { ASSERT_TRUE(client_->publish(msg::channel::kExecRequest, r)); }

  /// Final statuses (not RUNNING) of one exec id.
  std::vector<exec_status_t> finals(const std::string& exec_id) const {
    std::vector<exec_status_t> out;
    for (const auto& s : statuses_)
      if (s.exec_id == exec_id && s.state != exec_status_t::STATE_RUNNING) out.push_back(s);
    return out;
  }
  std::function<bool()> hasFinal(const std::string& exec_id) const {
    return [this, exec_id] { return !finals(exec_id).empty(); };
  }
  const world_state_t* lastStateWithId(int64_t id) const {
    for (auto it = states_.rbegin(); it != states_.rend(); ++it)
      if (it->state_id == id) return &*it;
    return nullptr;
  }

  /// What the coordinator predicts: the scene from the scene message, the
  /// plan re-simulated from the published start state.
  planner::Resimulation predict(const world_state_t& start, const planner::Plan& plan) {
    EXPECT_FALSE(scenes_.empty());
    auto scene = sim::Scene::loadString(scenes_.back().mjcf, "from scene_t");
    sim::World world(scene);
    return planner::resimulate(world, msg::snapshotOf(start, *scene), plan, [](const sim::World&) { return false; });
  }

  std::shared_ptr<msg::MemoryBus> lcm_;
  std::vector<msg::Subscription> subs_;
  std::unique_ptr<msg::Bus> server_bus_, client_;
  std::unique_ptr<SimServer> server_;
  std::vector<scene_t> scenes_;
  std::vector<world_state_t> states_;
  std::vector<exec_status_t> statuses_;
  std::vector<Event> events_;
  fs::path dir_;
  int restarts_ = 0;
};

TEST_F(SimServerTest, PublishesSceneAndStartState) {
  startServer(config([](SimServerConfig& c) { c.state_rate_hz = 20, c.scene_period_s = 0.1; }));
  ASSERT_TRUE(pollUntil([&] { return scenes_.size() >= 2 && states_.size() >= 3; }, 3.0));
  const scene_t& s = scenes_.front();
  std::ifstream in(kEasy);
  const std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  EXPECT_EQ(s.mjcf, text);
  EXPECT_EQ(s.scene_id, msg::sceneIdOf(text));
  EXPECT_EQ(s.name, kEasy);
  EXPECT_EQ(s.header.sender_id, server_bus_->senderId());
  EXPECT_NO_THROW(sim::Scene::loadString(s.mjcf, "from scene_t"));

  for (const auto& w : states_) {
    EXPECT_EQ(w.state_id, 1);
    EXPECT_EQ(w.scene_id, s.scene_id);
    EXPECT_EQ(w.source, "sim");
    EXPECT_EQ(w.violation, "");
  }
  const world_state_t& w = states_.front();
  sim::World fresh(server_->scenePtr());
  EXPECT_EQ(msg::snapshotOf(w, server_->scene()), fresh.snapshot());
  EXPECT_EQ(w.goal_object, "obj_0");
  EXPECT_EQ(w.num_objects, 4);
  EXPECT_EQ(server_->stateId(), 1);
  EXPECT_EQ(server_bus_->badMessages(), 0);
}

TEST_F(SimServerTest, ExecutesAPlanBitExactly) {
  startServer();
  ASSERT_TRUE(pollUntil([&] { return !states_.empty() && !scenes_.empty(); }));
  const world_state_t start = states_.front();
  const planner::Plan plan = straightPlan();
  const planner::Resimulation expected = predict(start, plan);
  ASSERT_TRUE(expected.valid);

  send(request("e1", 1, plan));
  ASSERT_TRUE(pollUntil(hasFinal("e1")));
  const exec_status_t done = finals("e1").front();
  EXPECT_EQ(done.state, exec_status_t::STATE_DONE) << done.reason;
  EXPECT_EQ(done.result_state_id, 2);
  EXPECT_EQ(done.controls_done, 2);
  EXPECT_EQ(done.controls_total, 2);
  EXPECT_EQ(server_->stateId(), 2);

  // RUNNING first; the new state before DONE.
  ASSERT_FALSE(statuses_.empty());
  EXPECT_EQ(statuses_.front().state, exec_status_t::STATE_RUNNING);
  EXPECT_EQ(statuses_.front().controls_done, 0);
  size_t state2_at = events_.size(), done_at = events_.size();
  for (size_t i = 0; i < events_.size(); ++i) {
    if (events_[i].kind == Event::kState && states_[events_[i].index].state_id == 2 && state2_at == events_.size())
      state2_at = i;
    if (events_[i].kind == Event::kStatus && statuses_[events_[i].index].state == exec_status_t::STATE_DONE)
      done_at = i;
  }
  ASSERT_LT(state2_at, events_.size());
  EXPECT_LT(state2_at, done_at);

  const world_state_t* after = lastStateWithId(2);
  ASSERT_NE(after, nullptr);
  const sim::Snapshot got = msg::snapshotOf(*after, server_->scene());
  ASSERT_EQ(got.size(), expected.final_state.size());
  EXPECT_EQ(std::memcmp(got.data(), expected.final_state.data(), got.size() * sizeof(double)), 0)
      << "the executed state differs from the re-simulated prediction";
  EXPECT_EQ(after->violation, "");
  EXPECT_GT(after->robot_pose[0], start.robot_pose[0] + 0.09);
  EXPECT_EQ(server_->stats().executed, 1);
}

TEST_F(SimServerTest, StopsAtAViolation) {
  startServer();
  ASSERT_TRUE(pollUntil([&] { return !states_.empty() && !scenes_.empty(); }));
  const planner::Resimulation expected = predict(states_.front(), crashPlan());
  ASSERT_FALSE(expected.valid);

  send(request("crash", 1, crashPlan()));
  ASSERT_TRUE(pollUntil(hasFinal("crash")));
  const exec_status_t s = finals("crash").front();
  EXPECT_EQ(s.state, exec_status_t::STATE_FAILED);
  EXPECT_EQ(s.reason, sim::violationName(expected.violation));
  EXPECT_EQ(s.controls_done, expected.failed_control);
  EXPECT_EQ(s.result_state_id, 2);
  EXPECT_EQ(server_->stateId(), 2);
  const world_state_t* after = lastStateWithId(2);
  ASSERT_NE(after, nullptr);
  EXPECT_EQ(after->violation, s.reason);
  EXPECT_EQ(msg::snapshotOf(*after, server_->scene()), expected.final_state);  // stays where it stopped
  EXPECT_EQ(server_->stats().failed, 1);
}

TEST_F(SimServerTest, RefusesStaleStartAndEmptyPlan) {
  startServer();
  ASSERT_TRUE(pollUntil([&] { return !states_.empty(); }));
  const sim::Snapshot before = server_->snapshot();

  send(request("stale", 7, straightPlan()));
  send(request("empty", 1, planner::Plan{}));
  ASSERT_TRUE(pollUntil([&] { return !finals("stale").empty() && !finals("empty").empty(); }));
  EXPECT_EQ(finals("stale").front().state, exec_status_t::STATE_REFUSED);
  EXPECT_EQ(finals("stale").front().reason, "stale_start");
  EXPECT_EQ(finals("empty").front().state, exec_status_t::STATE_REFUSED);
  EXPECT_EQ(finals("empty").front().reason, "empty_plan");
  pollFor(0.1);
  EXPECT_EQ(server_->stateId(), 1);
  EXPECT_EQ(server_->snapshot(), before);
  for (const auto& w : states_) EXPECT_EQ(w.state_id, 1);
  EXPECT_EQ(server_->stats().refused, 2);
  EXPECT_EQ(server_->stats().executed, 0);
}

TEST_F(SimServerTest, SameExecIdExecutesOnce) {
  startServer();
  ASSERT_TRUE(pollUntil([&] { return !states_.empty(); }));
  send(request("twice", 1, straightPlan()));
  ASSERT_TRUE(pollUntil(hasFinal("twice")));
  send(request("twice", 1, straightPlan()));  // a retry: new seq, same ids
  ASSERT_TRUE(pollUntil([&] { return finals("twice").size() == 2; }));
  pollFor(0.1);
  const auto f = finals("twice");
  ASSERT_EQ(f.size(), 2u);
  for (const auto& s : f) {
    EXPECT_EQ(s.state, exec_status_t::STATE_DONE);
    EXPECT_EQ(s.result_state_id, 2);
  }
  EXPECT_EQ(server_->stateId(), 2);
  EXPECT_EQ(server_->stats().executed, 1);
  EXPECT_EQ(server_->stats().repeated, 1);
  EXPECT_EQ(server_->stats().refused, 0);
}

TEST_F(SimServerTest, SurvivesMalformedDatagrams) {
  startServer();
  ASSERT_TRUE(pollUntil([&] { return !states_.empty(); }));
  const std::string ch = msg::channel::kExecRequest;
  std::mt19937 rng(7);
  std::vector<uint8_t> bytes(300);
  for (auto& b : bytes) b = static_cast<uint8_t>(rng());
  int sent = 0;
  auto raw = [&](const std::vector<uint8_t>& d) {
    ASSERT_TRUE(client_->publishRaw(ch, d.data(), d.size()));
    ++sent;
  };
  raw({1, 2, 3});
  raw(std::vector<uint8_t>(bytes.begin(), bytes.begin() + 36));
  raw(bytes);
  // The right fingerprint, then garbage; then huge length fields.
  std::vector<uint8_t> fp(8);
  const uint64_t hash = static_cast<uint64_t>(exec_request_t::getHash());
  for (int i = 0; i < 8; ++i) fp[i] = static_cast<uint8_t>(hash >> (56 - 8 * i));
  std::vector<uint8_t> g = fp;
  g.insert(g.end(), bytes.begin(), bytes.end());
  raw(g);
  g = fp;
  g.insert(g.end(), 64, 0xff);
  raw(g);
  g = fp;
  g.insert(g.end(), 64, 0x7f);
  raw(g);
  // A valid encoding, truncated at several points, and with a trailing byte.
  exec_request_t good = request("good", 1, straightPlan());
  good.header = {"forger", 1, msg::nowUtime()};
  std::vector<uint8_t> enc(static_cast<size_t>(good.getEncodedSize()));
  ASSERT_EQ(good.encode(enc.data(), 0, static_cast<int>(enc.size())), static_cast<int>(enc.size()));
  for (size_t cut : {size_t{9}, enc.size() / 2, enc.size() - 1}) raw(std::vector<uint8_t>(enc.begin(), enc.begin() + cut));
  g = enc;
  g.push_back(0);
  raw(g);
  // A datagram that decodes but fails validation (a non-finite control).
  exec_request_t bad = request("nan", 1, straightPlan());
  bad.header = {"forger", 2, msg::nowUtime()};
  bad.controls[0][0] = std::nan("");
  enc.assign(static_cast<size_t>(bad.getEncodedSize()), 0);
  bad.encode(enc.data(), 0, static_cast<int>(enc.size()));
  raw(enc);

  ASSERT_TRUE(pollUntil([&] { return server_bus_->counts()[ch].bad() == sent; }, 3.0))
      << server_bus_->countsSummary();
  EXPECT_EQ(server_bus_->counts()[ch].invalid, 1);
  EXPECT_EQ(server_bus_->counts()[ch].accepted, 0);
  EXPECT_TRUE(statuses_.empty());
  EXPECT_EQ(server_->stateId(), 1);

  // Still serving.
  send(request("after", 1, straightPlan()));
  ASSERT_TRUE(pollUntil(hasFinal("after")));
  EXPECT_EQ(finals("after").front().state, exec_status_t::STATE_DONE);
  EXPECT_EQ(server_->stateId(), 2);
}

TEST_F(SimServerTest, PacedExecutionPublishesAsItGoes) {
  // 3 x 0.5 s at 20x real time: 75 ms; every control's end is a state.
  startServer(config([](SimServerConfig& c) { c.state_rate_hz = 50, c.pace = 20; }));
  ASSERT_TRUE(pollUntil([&] { return !states_.empty() && !scenes_.empty(); }));
  const planner::Plan plan = straightPlan(3, 0.5);
  const planner::Resimulation expected = predict(states_.front(), plan);
  const auto t0 = std::chrono::steady_clock::now();
  send(request("paced", 1, plan));
  ASSERT_TRUE(pollUntil([&] { return server_->executing(); }));
  send(request("other", 1, straightPlan()));  // arrives while busy
  ASSERT_TRUE(pollUntil(hasFinal("paced")));
  const double took = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  EXPECT_GE(took, 0.07);
  EXPECT_EQ(finals("other").front().reason, "busy");

  const exec_status_t done = finals("paced").front();
  EXPECT_EQ(done.state, exec_status_t::STATE_DONE);
  EXPECT_EQ(done.result_state_id, 4);
  ASSERT_NE(lastStateWithId(2), nullptr);
  ASSERT_NE(lastStateWithId(3), nullptr);
  ASSERT_NE(lastStateWithId(4), nullptr);
  EXPECT_EQ(msg::snapshotOf(*lastStateWithId(4), server_->scene()), expected.final_state);
  // State ids only grow along the stream.
  for (size_t i = 1; i < states_.size(); ++i) EXPECT_GE(states_[i].state_id, states_[i - 1].state_id);
  // Intermediate states match the re-simulation's poses.
  EXPECT_DOUBLE_EQ(lastStateWithId(2)->robot_pose[0], expected.states[1].robot.x);
  EXPECT_DOUBLE_EQ(lastStateWithId(3)->robot_pose[0], expected.states[2].robot.x);
}

TEST_F(SimServerTest, StateFileResumesAfterARestart) {
  const std::string file = (dir_ / "sim_state.json").string();
  startServer(withStateFile(file));
  EXPECT_FALSE(server_->resumed());
  ASSERT_TRUE(fs::exists(file));
  ASSERT_TRUE(pollUntil([&] { return !states_.empty(); }));
  send(request("before-restart", 1, straightPlan()));
  ASSERT_TRUE(pollUntil(hasFinal("before-restart")));
  const sim::Snapshot at2 = server_->snapshot();
  ASSERT_EQ(server_->stateId(), 2);

  startServer(withStateFile(file));  // "killed and restarted"
  EXPECT_TRUE(server_->resumed());
  EXPECT_EQ(server_->stateId(), 2);
  EXPECT_EQ(server_->snapshot(), at2);  // bit-exact through JSON
  states_.clear();
  ASSERT_TRUE(pollUntil([&] { return !states_.empty(); }));
  EXPECT_EQ(states_.front().state_id, 2);
  // The retry of a request executed before the restart is still answered, not run.
  const size_t before = finals("before-restart").size();
  send(request("before-restart", 1, straightPlan()));
  ASSERT_TRUE(pollUntil([&] { return finals("before-restart").size() == before + 1; }));
  EXPECT_EQ(finals("before-restart").back().state, exec_status_t::STATE_DONE);
  EXPECT_EQ(finals("before-restart").back().result_state_id, 2);
  EXPECT_EQ(server_->stateId(), 2);
  EXPECT_FALSE(fs::exists(file + ".tmp." + std::to_string(getpid())));
}

TEST_F(SimServerTest, ExecutionInterruptedByARestartIsReportedFailed) {
  const std::string file = (dir_ / "sim_state.json").string();
  startServer(config([&](SimServerConfig& c) { c.state_file = file, c.pace = 10; }));
  ASSERT_TRUE(pollUntil([&] { return !states_.empty(); }));
  send(request("cut", 1, straightPlan(3, 0.5)));  // 50 ms per control
  ASSERT_TRUE(pollUntil([&] { return server_->stateId() == 3; }));
  const sim::Snapshot at3 = server_->snapshot();

  startServer(withStateFile(file));  // killed after two of three controls
  EXPECT_TRUE(server_->resumed());
  EXPECT_EQ(server_->stateId(), 3);
  EXPECT_EQ(server_->snapshot(), at3);
  ASSERT_TRUE(pollUntil(hasFinal("cut")));
  exec_status_t s = finals("cut").front();
  EXPECT_EQ(s.state, exec_status_t::STATE_FAILED);
  EXPECT_EQ(s.reason, "interrupted");
  EXPECT_EQ(s.controls_done, 2);
  EXPECT_EQ(s.result_state_id, 3);
  send(request("cut", 1, straightPlan(3, 0.5)));  // its retry gets the same answer
  ASSERT_TRUE(pollUntil([&] { return finals("cut").size() == 2; }));
  EXPECT_EQ(finals("cut").back().reason, "interrupted");
  EXPECT_EQ(server_->stateId(), 3);
}

TEST_F(SimServerTest, MismatchingOrCorruptStateFileIsIgnored) {
  const std::string file = (dir_ / "other.json").string();
  {
    std::ofstream out(file);
    out << R"({"format": "grtc-sim-state/1", "scene_id": "0123456789abcdef", "state_id": 9, "snapshot": [1, 2]})";
  }
  startServer(withStateFile(file));
  EXPECT_FALSE(server_->resumed());
  EXPECT_EQ(server_->stateId(), 1);

  for (const char* text : {"{not json", "[]", R"({"format": "grtc-sim-state/1"})"}) {
    {
      std::ofstream out(file);
      out << text;
    }
    startServer(withStateFile(file));
    EXPECT_FALSE(server_->resumed()) << text;
    EXPECT_EQ(server_->stateId(), 1) << text;
  }
  // The right scene but a snapshot of the wrong size.
  {
    std::ofstream out(file);
    out << R"({"format": "grtc-sim-state/1", "scene_id": ")" << server_->sceneId()
        << R"(", "state_id": 4, "snapshot": [1, 2, 3]})";
  }
  startServer(withStateFile(file));
  EXPECT_FALSE(server_->resumed());
  EXPECT_EQ(server_->stateId(), 1);
}

TEST_F(SimServerTest, RejectsBadConfigAndScene) {
  EXPECT_THROW(SimServer(*server_bus_, sim_server::serveSceneFile(kEasy), config([](SimServerConfig& c) { c.pace = -1; })), InputError);
  EXPECT_THROW(SimServer(*server_bus_, sim_server::serveSceneFile(kEasy), withStateFile("/nonexistent/dir/s.json")),
               InputError);
  EXPECT_THROW(sim_server::serveSceneFile("/nonexistent.xml"), InputError);
  EXPECT_THROW(sim_server::serveScene("<mujoco>", "bad.xml"), InputError);
  EXPECT_THROW(sim_server::serveScene(std::string(70000, ' '), "huge.xml"), InputError);
}

}  // namespace
}  // namespace grtc
