// The planning worker on an in-process bus (one shared MemoryBus): its plans
// equal the in-process plans for the same subproblem and seed; it answers only
// its own requests, holds requests for a scene it has not seen, cancels,
// re-publishes answered requests, refuses bad requests, and shrugs off
// malformed datagrams.
#include <gtest/gtest.h>

#include <chrono>
#include <fstream>
#include <functional>
#include <sstream>
#include <string>
#include <vector>

#include "grtc/messaging/bus.h"
#include "grtc/messaging/memory_bus.h"
#include "grtc/messaging/lcm_bus.h"
#include "grtc/messaging/channels.h"
#include "grtc/messaging/convert.h"
#include "grtc/planner/subproblem.h"
#include "grtc/sim/scene.h"
#include "grtc/sim/world.h"
#include "grtc/worker/worker.h"

namespace {

using namespace grtc;
using grtc_msgs::plan_request_t;
using grtc_msgs::plan_result_t;
using grtc_msgs::worker_heartbeat_t;
using Clock = std::chrono::steady_clock;
namespace channel = msg::channel;

constexpr const char* kWorkerId = "worker-under-test";

std::string readFile(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  EXPECT_TRUE(in) << path;
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

struct TestScene {
  std::string id;
  std::string name;
  std::string mjcf;
  std::shared_ptr<const sim::Scene> scene;
  sim::Snapshot start;
};

TestScene loadScene(const std::string& relative) {
  TestScene s;
  s.name = relative;
  s.mjcf = readFile(std::string(GRTC_SOURCE_DIR) + "/" + relative);
  s.id = msg::sceneIdOf(s.mjcf);
  s.scene = sim::Scene::loadString(s.mjcf, relative);
  s.start = sim::World(s.scene).snapshot();
  return s;
}

/// The brief's reach: KPIECE, seed 1, 20 s, bounds 0.05/0.05, 1 s controls, bias 0.1.
planner::Subproblem reachSubproblem(const TestScene& s, bool try_direct) {
  planner::Subproblem sub;
  sub.kind = planner::SubproblemKind::kReach;
  sub.start = s.start;
  sub.config.planner = planner::PlannerKind::kKpiece;
  sub.config.seed = 1;
  sub.config.time_limit_s = 20;
  sub.config.bounds = {0.05, 0.05};
  sub.config.control_duration_s = 1.0;
  sub.config.goal_bias = 0.1;
  sub.config.try_direct = try_direct;
  return sub;
}

class WorkerTest : public ::testing::Test {
 protected:
  void SetUp() override { startWorker({}); }
  void TearDown() override {
    worker.reset();
    worker_bus.reset();
  }

  /// A fresh worker on a fresh Bus of its own (one Bus keeps one subscription per channel).
  void startWorker(worker::WorkerConfig config) {
    worker.reset();
    worker_bus.reset();
    config.heartbeat_hz = 20;  // quick tests
    worker_bus = std::make_unique<msg::Bus>(lcm, kWorkerId);
    worker = std::make_unique<worker::Worker>(*worker_bus, kWorkerId, config);
    if (!subscribed) {
      subscribed = true;
      subs.push_back(test_bus.subscribe<plan_result_t>(channel::kPlanResult, [this](const plan_result_t& m) { results.push_back(m); }));
      subs.push_back(test_bus.subscribe<worker_heartbeat_t>(channel::kWorkerHeartbeat, [this](const worker_heartbeat_t& m) {
        if (m.worker_id == kWorkerId) heartbeats.push_back(m);
      }));
      subs.push_back(test_bus.subscribe<grtc_msgs::plan_progress_t>(channel::kPlanProgress,
                                                     [this](const grtc_msgs::plan_progress_t& m) { progress.push_back(m); }));
    }
  }

  /// Handles the bus and ticks the worker until `done` or `timeout_s`.
  bool spinUntil(const std::function<bool()>& done, double timeout_s) {
    const auto deadline = Clock::now() + std::chrono::duration<double>(timeout_s);
    while (Clock::now() < deadline) {
      test_bus.handle(5);
      worker->tick();
      if (done()) return true;
    }
    return done();
  }
  void spinFor(double seconds) {
    spinUntil([] { return false; }, seconds);
  }

  void publishScene(const TestScene& s) {
    grtc_msgs::scene_t m{};
    m.scene_id = s.id;
    m.name = s.name;
    m.mjcf = s.mjcf;
    ASSERT_TRUE(test_bus.publish(channel::kScene, m));
  }
  /// Publishes the scene and waits until the worker has loaded it.
  void giveScene(const TestScene& s) {
    const size_t before = worker->scenesLoaded();
    auto dropped = [&] { return worker_bus->counts()[channel::kScene].bad(); };
    const long long dropped_before = dropped();
    publishScene(s);
    spinUntil([&] { return worker->scenesLoaded() > before || dropped() > dropped_before; }, 5);
    ASSERT_GT(worker->scenesLoaded(), before)
        << "the worker did not load " << s.name << "; its bus: " << worker_bus->countsSummary();
  }

  plan_request_t request(const planner::Subproblem& sub, const TestScene& s, const std::string& request_id,
                         const std::string& worker_id = kWorkerId) {
    return msg::requestFor(sub, "session-1", request_id, worker_id, s.id, 0);
  }

  void publish(plan_request_t req) { ASSERT_TRUE(test_bus.publish(channel::kPlanRequest, req)); }

  std::vector<plan_result_t> resultsFor(const std::string& request_id) const {
    std::vector<plan_result_t> out;
    for (const auto& r : results)
      if (r.request_id == request_id) out.push_back(r);
    return out;
  }
  bool hasResult(const std::string& request_id) const { return !resultsFor(request_id).empty(); }

  /// Waits for the result of `request_id`.
  plan_result_t awaitResult(const std::string& request_id, double timeout_s = 25) {
    EXPECT_TRUE(spinUntil([&] { return hasResult(request_id); }, timeout_s)) << "no result for " << request_id;
    auto rs = resultsFor(request_id);
    return rs.empty() ? plan_result_t() : rs.front();
  }

  bool sawBusyWith(const std::string& request_id) const {
    for (const auto& h : heartbeats)
      if (h.busy && h.request_id == request_id) return true;
    return false;
  }

  /// The worker's plan equals the in-process plan bit for bit.
  static void expectSamePlan(const plan_result_t& m, const planner::PlanResult& local) {
    ASSERT_EQ(m.success, local.success);
    ASSERT_EQ(m.num_controls, static_cast<int>(local.plan.controls.size()));
    ASSERT_EQ(m.durations_s.size(), local.plan.durations_s.size());
    for (size_t i = 0; i < local.plan.controls.size(); ++i) {
      EXPECT_EQ(m.controls[i][0], local.plan.controls[i].vx) << "control " << i;
      EXPECT_EQ(m.controls[i][1], local.plan.controls[i].vy) << "control " << i;
      EXPECT_EQ(m.controls[i][2], local.plan.controls[i].wz) << "control " << i;
      EXPECT_EQ(m.durations_s[i], local.plan.durations_s[i]) << "control " << i;
    }
    ASSERT_EQ(m.final_state.size(), local.resim.final_state.size());
    for (size_t i = 0; i < m.final_state.size(); ++i) EXPECT_EQ(m.final_state[i], local.resim.final_state[i]) << i;
    EXPECT_EQ(m.direct, local.direct);
    EXPECT_EQ(m.propagations, local.stats.propagations);
  }

  std::shared_ptr<msg::MemoryBus> lcm = std::make_shared<msg::MemoryBus>();
  std::vector<msg::Subscription> subs;
  msg::Bus test_bus{lcm, "test-coordinator"};
  std::unique_ptr<msg::Bus> worker_bus;
  std::unique_ptr<worker::Worker> worker;
  bool subscribed = false;
  std::vector<plan_result_t> results;
  std::vector<worker_heartbeat_t> heartbeats;
  std::vector<grtc_msgs::plan_progress_t> progress;
};

TEST_F(WorkerTest, ReachPlanEqualsTheInProcessPlan) {
  const TestScene easy = loadScene("scenes/easy.xml");
  ASSERT_NO_FATAL_FAILURE(giveScene(easy));
  const planner::Subproblem sub = reachSubproblem(easy, /*try_direct=*/true);
  publish(request(sub, easy, "session-1/0/reach/1"));
  const plan_result_t m = awaitResult("session-1/0/reach/1");
  EXPECT_TRUE(m.success) << m.failure_reason;
  EXPECT_EQ(m.worker_id, kWorkerId);
  EXPECT_EQ(m.session_id, "session-1");
  EXPECT_EQ(m.seed, 1);
  EXPECT_GT(m.num_controls, 0);

  // The same subproblem in this process (after the worker is done: OMPL's seed is global).
  expectSamePlan(m, planner::solveSubproblem(easy.scene, sub));

  // Busy with it, then idle with one request done.
  ASSERT_TRUE(spinUntil([&] { return !heartbeats.empty() && !heartbeats.back().busy; }, 2));
  EXPECT_TRUE(sawBusyWith("session-1/0/reach/1"));
  size_t busy_at = heartbeats.size();
  for (size_t i = 0; i < heartbeats.size(); ++i)
    if (heartbeats[i].busy) busy_at = std::min(busy_at, i);
  ASSERT_LT(busy_at, heartbeats.size());
  bool idle_after = false;
  for (size_t i = busy_at; i < heartbeats.size(); ++i) idle_after = idle_after || !heartbeats[i].busy;
  EXPECT_TRUE(idle_after);
  const worker_heartbeat_t& last = heartbeats.back();
  EXPECT_EQ(last.requests_done, 1);
  EXPECT_EQ(last.request_id, "");
  EXPECT_EQ(last.bad_messages, 0);
  EXPECT_GT(last.pid, 0);
  EXPECT_FALSE(last.host.empty());
  EXPECT_FALSE(worker->busy());
}

TEST_F(WorkerTest, SampledPlansEqualTheInProcessPlans) {
  const TestScene easy = loadScene("scenes/easy.xml");
  ASSERT_NO_FATAL_FAILURE(giveScene(easy));
  planner::Subproblem kpiece = reachSubproblem(easy, /*try_direct=*/false);
  planner::Subproblem rrt = kpiece;
  rrt.config.planner = planner::PlannerKind::kRrt;
  rrt.config.seed = 2;
  publish(request(kpiece, easy, "s/0/reach/kpiece"));
  const plan_result_t m1 = awaitResult("s/0/reach/kpiece");
  publish(request(rrt, easy, "s/0/reach/rrt"));
  const plan_result_t m2 = awaitResult("s/0/reach/rrt");
  ASSERT_TRUE(m1.success) << m1.failure_reason;
  ASSERT_TRUE(m2.success) << m2.failure_reason;
  EXPECT_FALSE(m1.direct);
  expectSamePlan(m1, planner::solveSubproblem(easy.scene, kpiece));
  expectSamePlan(m2, planner::solveSubproblem(easy.scene, rrt));
}

TEST_F(WorkerTest, MarginedRequestPlansWithItsMargins) {
  // A margined request (GRTC_PLAN_REQUEST_MARGINED) is planned under its
  // margins: the plan equals the in-process plan of the margined subproblem,
  // ends with the goal inside the stricter grasp window, and differs from
  // the plain subproblem's plan (which stops where the goal first counts).
  const TestScene easy = loadScene("scenes/easy.xml");
  ASSERT_NO_FATAL_FAILURE(giveScene(easy));
  planner::Subproblem plain = reachSubproblem(easy, /*try_direct=*/true);
  planner::Subproblem margined = plain;
  const planner::ExecutionMargins margins{0.01, 0.008, 0.003};
  planner::applyMargins(margins, margined);
  grtc_msgs::margined_plan_request_t m = msg::marginedRequestFor(request(margined, easy, "s/0/reach/m"), margins);
  ASSERT_TRUE(test_bus.publish(channel::kPlanRequestMargined, m));
  const plan_result_t r = awaitResult("s/0/reach/m");
  ASSERT_TRUE(r.success) << r.failure_reason;
  const planner::PlanResult local = planner::solveSubproblem(easy.scene, margined);
  expectSamePlan(r, local);
  sim::World end(easy.scene);
  end.restore(sim::Snapshot(r.final_state.begin(), r.final_state.end()));
  EXPECT_TRUE(end.graspStatus(margined.grasp).reached());
  const planner::PlanResult unmargined = planner::solveSubproblem(easy.scene, plain);
  ASSERT_TRUE(unmargined.success);
  end.restore(unmargined.resim.final_state);
  EXPECT_TRUE(end.goalReached());
  EXPECT_FALSE(end.graspStatus(margined.grasp).reached()) << "the plain plan already ends 8 mm inside";
  // A margined request whose margins are out of range is dropped by the bus.
  m.shelf_clearance_m = 0.2;
  m.request.request_id = "s/0/reach/bad";
  ASSERT_TRUE(test_bus.publish(channel::kPlanRequestMargined, m));
  spinFor(0.3);
  EXPECT_FALSE(hasResult("s/0/reach/bad"));
  EXPECT_EQ(worker_bus->counts()[channel::kPlanRequestMargined].bad(), 1);
}

TEST_F(WorkerTest, IgnoresRequestsForOtherWorkers) {
  const TestScene easy = loadScene("scenes/easy.xml");
  ASSERT_NO_FATAL_FAILURE(giveScene(easy));
  publish(request(reachSubproblem(easy, true), easy, "s/0/reach/other", "worker-someone-else"));
  spinFor(0.7);
  EXPECT_FALSE(hasResult("s/0/reach/other"));
  EXPECT_FALSE(sawBusyWith("s/0/reach/other"));
  EXPECT_FALSE(heartbeats.empty());
  EXPECT_EQ(worker->requestsDone(), 0);
}

TEST_F(WorkerTest, CancelStopsALongRequestQuickly) {
  const TestScene hard = loadScene("scenes/bench/scene_01.xml");
  ASSERT_NO_FATAL_FAILURE(giveScene(hard));
  planner::Subproblem sub = reachSubproblem(hard, /*try_direct=*/false);
  sub.config.time_limit_s = 30;
  const plan_request_t req = request(sub, hard, "s/0/reach/long");
  publish(req);
  ASSERT_TRUE(spinUntil([&] { return sawBusyWith("s/0/reach/long"); }, 5));
  spinFor(1.0);
  ASSERT_FALSE(hasResult("s/0/reach/long"));
  EXPECT_FALSE(progress.empty()) << "progress about every 0.5 s";
  for (const auto& p : progress) {
    EXPECT_EQ(p.request_id, "s/0/reach/long");
    EXPECT_EQ(p.worker_id, kWorkerId);
    EXPECT_EQ(p.budget_s, 30);
  }

  // The same request again while planning it: ignored. A request for another
  // id while busy: ignored. A cancel addressed to another worker: ignored.
  publish(req);
  publish(request(sub, hard, "s/0/reach/second"));
  grtc_msgs::plan_cancel_t other{};
  other.session_id = "session-1";
  other.request_id = "s/0/reach/long";
  other.worker_id = "worker-someone-else";
  ASSERT_TRUE(test_bus.publish(channel::kPlanCancel, other));
  spinFor(0.3);
  EXPECT_TRUE(worker->busy());
  EXPECT_EQ(worker->currentRequest(), "s/0/reach/long");
  EXPECT_FALSE(hasResult("s/0/reach/long"));
  EXPECT_FALSE(hasResult("s/0/reach/second"));

  grtc_msgs::plan_cancel_t cancel{};
  cancel.session_id = "session-1";
  cancel.request_id = "s/0/reach/long";
  cancel.worker_id = kWorkerId;
  cancel.reason = "race won by another worker";
  const auto t_cancel = Clock::now();
  ASSERT_TRUE(test_bus.publish(channel::kPlanCancel, cancel));
  const plan_result_t m = awaitResult("s/0/reach/long", 5);
  const double took = std::chrono::duration<double>(Clock::now() - t_cancel).count();
  EXPECT_FALSE(m.success);
  EXPECT_EQ(m.failure_reason, "cancelled");
  EXPECT_LT(took, 2.0);
  EXPECT_LT(m.planning_time_s, 5.0);
  ASSERT_TRUE(spinUntil([&] { return !heartbeats.back().busy; }, 2));
  EXPECT_EQ(resultsFor("s/0/reach/long").size(), 1u);
  EXPECT_FALSE(hasResult("s/0/reach/second"));
  EXPECT_EQ(heartbeats.back().requests_done, 1);
}

TEST_F(WorkerTest, DuplicateRequestIdGetsTheSameResultAgain) {
  const TestScene easy = loadScene("scenes/easy.xml");
  ASSERT_NO_FATAL_FAILURE(giveScene(easy));
  const plan_request_t req = request(reachSubproblem(easy, true), easy, "s/0/reach/dup");
  publish(req);
  const plan_result_t first = awaitResult("s/0/reach/dup");
  ASSERT_TRUE(first.success) << first.failure_reason;
  publish(req);  // as a coordinator resends when it missed the result
  ASSERT_TRUE(spinUntil([&] { return resultsFor("s/0/reach/dup").size() == 2; }, 3));
  const plan_result_t again = resultsFor("s/0/reach/dup")[1];
  EXPECT_GT(again.header.seq, first.header.seq);
  EXPECT_EQ(again.success, first.success);
  EXPECT_EQ(again.controls, first.controls);
  EXPECT_EQ(again.durations_s, first.durations_s);
  EXPECT_EQ(again.final_state, first.final_state);
  EXPECT_EQ(again.planning_time_s, first.planning_time_s);
  EXPECT_EQ(worker->requestsDone(), 1);  // not planned twice
}

TEST_F(WorkerTest, UnknownObjectIsABadRequest) {
  const TestScene easy = loadScene("scenes/easy.xml");
  ASSERT_NO_FATAL_FAILURE(giveScene(easy));
  plan_request_t req = request(reachSubproblem(easy, true), easy, "s/0/push/1");
  req.kind = plan_request_t::KIND_PUSH;
  req.object = "no_such_object";
  req.target_x = 1.4;
  req.target_y = 0.0;
  req.target_radius = 0.1;
  publish(req);
  const plan_result_t m = awaitResult("s/0/push/1", 5);
  EXPECT_FALSE(m.success);
  EXPECT_EQ(m.failure_reason.rfind("bad_request: ", 0), 0u) << m.failure_reason;
  EXPECT_NE(m.failure_reason.find("no_such_object"), std::string::npos) << m.failure_reason;

  // A start state of the wrong size too.
  plan_request_t short_start = request(reachSubproblem(easy, true), easy, "s/0/reach/short");
  short_start.start.resize(3);
  short_start.start_size = 3;
  publish(short_start);
  const plan_result_t m2 = awaitResult("s/0/reach/short", 5);
  EXPECT_EQ(m2.failure_reason.rfind("bad_request: ", 0), 0u) << m2.failure_reason;
  EXPECT_FALSE(worker->busy());
}

TEST_F(WorkerTest, MalformedDatagramsAreCountedAndTheWorkerKeepsWorking) {
  const TestScene easy = loadScene("scenes/easy.xml");
  ASSERT_NO_FATAL_FAILURE(giveScene(easy));
  plan_request_t req = request(reachSubproblem(easy, true), easy, "s/0/reach/after-garbage");
  req.header.sender_id = "fuzzer";
  req.header.seq = 1;
  req.header.utime = msg::nowUtime();
  std::vector<uint8_t> valid(static_cast<size_t>(req.getEncodedSize()));
  ASSERT_EQ(req.encode(valid.data(), 0, static_cast<int>(valid.size())), static_cast<int>(valid.size()));

  std::vector<std::vector<uint8_t>> bad;
  bad.push_back({1, 2, 3});                                                  // shorter than a fingerprint
  bad.push_back(std::vector<uint8_t>(64, 0xAB));                             // wrong fingerprint
  bad.push_back(std::vector<uint8_t>(valid.begin(), valid.begin() + 40));    // truncated
  std::vector<uint8_t> trailing = valid;
  trailing.push_back(0);
  bad.push_back(trailing);                                                   // trailing bytes
  std::vector<uint8_t> huge(valid.begin(), valid.begin() + 8);
  huge.insert(huge.end(), 64, 0xFF);                                         // absurd length fields
  bad.push_back(huge);
  plan_request_t nan_req = req;
  nan_req.start[0] = std::nan("");
  std::vector<uint8_t> nan_bytes(static_cast<size_t>(nan_req.getEncodedSize()));
  nan_req.encode(nan_bytes.data(), 0, static_cast<int>(nan_bytes.size()));
  bad.push_back(nan_bytes);                                                  // well formed, invalid
  for (int round = 0; round < 3; ++round)
    for (const auto& b : bad) ASSERT_TRUE(test_bus.publishRaw(channel::kPlanRequest, b.data(), b.size()));
  const long long n_bad = 3 * static_cast<long long>(bad.size());

  ASSERT_TRUE(spinUntil([&] { return !heartbeats.empty() && heartbeats.back().bad_messages >= n_bad; }, 3))
      << "bad_messages " << (heartbeats.empty() ? -1 : heartbeats.back().bad_messages);
  EXPECT_EQ(heartbeats.back().bad_messages, n_bad);
  EXPECT_FALSE(hasResult("s/0/reach/after-garbage"));

  // Still working.
  req.header = grtc_msgs::header_t();
  publish(req);
  const plan_result_t m = awaitResult("s/0/reach/after-garbage", 10);
  EXPECT_TRUE(m.success) << m.failure_reason;
}

TEST_F(WorkerTest, RequestBeforeItsSceneWaitsForIt) {
  const TestScene easy = loadScene("scenes/easy.xml");
  publish(request(reachSubproblem(easy, true), easy, "s/0/reach/early"));
  ASSERT_TRUE(spinUntil([&] { return sawBusyWith("s/0/reach/early"); }, 2));  // held, and says so
  spinFor(0.3);
  EXPECT_FALSE(hasResult("s/0/reach/early"));
  publishScene(easy);
  const plan_result_t m = awaitResult("s/0/reach/early", 10);
  EXPECT_TRUE(m.success) << m.failure_reason;
}

TEST_F(WorkerTest, RequestForASceneThatNeverComesTimesOut) {
  worker::WorkerConfig config;
  config.scene_wait_s = 0.5;
  startWorker(config);
  const TestScene easy = loadScene("scenes/easy.xml");
  plan_request_t req = request(reachSubproblem(easy, true), easy, "s/0/reach/nowhere");
  const auto t0 = Clock::now();
  publish(req);
  const plan_result_t m = awaitResult("s/0/reach/nowhere", 5);
  EXPECT_EQ(m.failure_reason, "unknown_scene");
  EXPECT_GE(std::chrono::duration<double>(Clock::now() - t0).count(), 0.45);
  ASSERT_TRUE(spinUntil([&] { return !heartbeats.back().busy; }, 1));

  // Not remembered: once the scene is there, the same request is planned.
  ASSERT_NO_FATAL_FAILURE(giveScene(easy));
  publish(req);
  ASSERT_TRUE(spinUntil([&] { return resultsFor("s/0/reach/nowhere").size() == 2; }, 10));
  EXPECT_TRUE(resultsFor("s/0/reach/nowhere")[1].success);
}

TEST_F(WorkerTest, SceneWithAWrongIdIsDropped) {
  TestScene easy = loadScene("scenes/easy.xml");
  TestScene forged = easy;
  forged.id = "0123456789abcdef";
  publishScene(forged);
  grtc_msgs::scene_t broken{};
  broken.mjcf = "<mujoco><worldbody><geom type='nonsense'/></worldbody></mujoco>";
  broken.scene_id = msg::sceneIdOf(broken.mjcf);
  broken.name = "broken.xml";
  ASSERT_TRUE(test_bus.publish(channel::kScene, broken));
  spinFor(0.3);
  EXPECT_EQ(worker->scenesLoaded(), 0u);
  ASSERT_NO_FATAL_FAILURE(giveScene(easy));  // the worker keeps running and takes a good scene
}

TEST_F(WorkerTest, ShutdownCancelsThePlanAndAnswers) {
  const TestScene hard = loadScene("scenes/bench/scene_01.xml");
  ASSERT_NO_FATAL_FAILURE(giveScene(hard));
  planner::Subproblem sub = reachSubproblem(hard, false);
  sub.config.time_limit_s = 30;
  publish(request(sub, hard, "s/0/reach/shutdown"));
  ASSERT_TRUE(spinUntil([&] { return worker->busy(); }, 5));
  spinFor(0.3);
  const auto t0 = Clock::now();
  worker->shutdown();
  EXPECT_LT(std::chrono::duration<double>(Clock::now() - t0).count(), 2.0);
  EXPECT_FALSE(worker->busy());
  spinFor(0.1);
  const auto rs = resultsFor("s/0/reach/shutdown");
  ASSERT_EQ(rs.size(), 1u);
  EXPECT_EQ(rs[0].failure_reason, "cancelled");
}

}  // namespace
