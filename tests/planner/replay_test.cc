// grtc-replay's library on logs written by hand: a reach on scenes/easy.xml
// is replanned and reproduced bit for bit; a tampered plan is caught; garbage
// is counted and skipped; a missing or foreign file is bad input.
#include <gtest/gtest.h>
#include <lcm/lcm-cpp.hpp>

#include <fstream>
#include <sstream>

#include "grtc/common/errors.h"
#include "grtc/messaging/auth.h"
#include "grtc/messaging/channels.h"
#include "grtc/messaging/convert.h"
#include "grtc/messaging/validate.h"
#include "grtc/replay/session_replay.h"
#include "grtc/sim/scene.h"
#include "grtc_msgs/scene_t.hpp"
#include "grtc_msgs/session_status_t.hpp"
#include "grtc_msgs/worker_heartbeat_t.hpp"

namespace grtc::replay {
namespace {

namespace ch = msg::channel;
using Bytes = std::vector<uint8_t>;
constexpr int64_t kT0 = 1765537200000000;  // utime of the first event

std::string readText(const std::string& path) {
  std::ifstream in(path);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

template <class T>
Bytes encode(const T& m) {
  Bytes b(static_cast<size_t>(m.getEncodedSize()));
  EXPECT_EQ(m.encode(b.data(), 0, static_cast<int>(b.size())), static_cast<int>(b.size()));
  return b;
}

class LogWriter {
 public:
  explicit LogWriter(const std::string& path) : file_(path, "w") { EXPECT_TRUE(file_.good()); }
  void raw(const std::string& channel, const Bytes& b, double t_s) {
    lcm::LogEvent e;
    e.eventnum = n_++;
    e.timestamp = kT0 + static_cast<int64_t>(t_s * 1e6);
    e.channel = channel;
    e.datalen = static_cast<int32_t>(b.size());
    e.data = const_cast<uint8_t*>(b.data());
    EXPECT_EQ(file_.writeEvent(&e), 0);
  }
  /// Fills the header (sender, next seq of that sender, time) and writes,
  /// signed with `key` when one is given (as a Bus with a lab key sends it).
  template <class T>
  void put(const std::string& channel, T m, const std::string& sender, double t_s, const msg::LabKey* key = nullptr) {
    m.header = {sender, ++seq_[sender], kT0 + static_cast<int64_t>(t_s * 1e6)};
    const Bytes b = encode(m);
    raw(channel, key ? msg::signDatagram(*key, channel, b.data(), b.size()) : b, t_s);
  }
  void garbage(double t_s) {
    raw(ch::kPlanRequest, {0xde, 0xad, 0xbe, 0xef, 1, 2, 3, 4, 5, 6, 7, 8, 9}, t_s);  // wrong fingerprint
    raw(ch::kPlanResult, {1, 2, 3}, t_s);                                           // too short
    Bytes b(400, 0xff);                                                              // fingerprint, then garbage
    const int64_t h = grtc_msgs::scene_t::getHash();
    for (int i = 0; i < 8; ++i) b[i] = static_cast<uint8_t>(static_cast<uint64_t>(h) >> (56 - 8 * i));
    raw(ch::kScene, b, t_s);
    raw("OTHER_CHANNEL", {1, 2, 3, 4, 5, 6, 7, 8, 9, 10}, t_s);
  }

 private:
  lcm::LogFile file_;
  int64_t n_ = 0;
  std::map<std::string, int64_t> seq_;
};

// One reach on easy.xml from its start state (KPIECE, seed 1, try_direct), as
// the coordinator would request it and a worker would answer it.
class ReplayTest : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    mjcf_ = new std::string(readText(std::string(GRTC_SOURCE_DIR) + "/scenes/easy.xml"));
    auto scene = sim::Scene::loadString(*mjcf_, "easy.xml");
    planner::Subproblem sub;
    sub.kind = planner::SubproblemKind::kReach;
    sub.start = sim::World(scene).snapshot();
    sub.config.planner = planner::PlannerKind::kKpiece;
    sub.config.seed = 1;
    sub.config.try_direct = true;
    sub.config.time_limit_s = 30;
    request_ = new grtc_msgs::plan_request_t(
        msg::requestFor(sub, "s1", "s1/0/reach/1", "worker-a", msg::sceneIdOf(*mjcf_), 1));
    const planner::PlanResult r = planner::solveSubproblem(scene, sub);
    ASSERT_TRUE(r.success) << r.failure_reason;
    result_ = new grtc_msgs::plan_result_t(msg::resultMessageFor(r, *request_, "worker-a"));
  }
  static void TearDownTestSuite() {
    delete mjcf_;
    delete request_;
    delete result_;
  }

  std::string path(const std::string& name) { return testing::TempDir() + "/replay_" + name + ".lcm"; }

  static grtc_msgs::scene_t sceneMessage() {
    grtc_msgs::scene_t scene{};
    scene.header = {"sim-test", 1, kT0};
    scene.scene_id = msg::sceneIdOf(*mjcf_);
    scene.name = "easy.xml";
    scene.mjcf = *mjcf_;
    return scene;
  }

  /// A small session: scene, worker, request, garbage, result (and a
  /// duplicate of it), the worker going quiet, the outcome.
  std::string writeSession(const std::string& name, const grtc_msgs::plan_result_t& result) {
    const std::string p = path(name);
    LogWriter log(p);
    const grtc_msgs::scene_t scene = sceneMessage();
    log.put(ch::kScene, scene, "sim-test", 0.0);
    grtc_msgs::worker_heartbeat_t hb{};
    hb.worker_id = "worker-a", hb.host = "test", hb.pid = 42;
    log.put(ch::kWorkerHeartbeat, hb, "worker-a", 0.1);
    grtc_msgs::session_status_t status{};
    status.session_id = "s1", status.scene_id = scene.scene_id, status.state = "reach", status.source = "scripted:x";
    status.action = "reach the goal", status.session_budget_s = 300;
    log.put(ch::kSessionStatus, status, "coordinator-test", 0.2);
    log.put(ch::kPlanRequest, *request_, "coordinator-test", 0.3);
    log.put(ch::kPlanRequest, *request_, "coordinator-test", 0.35);  // re-sent: one request
    log.garbage(0.4);
    log.put(ch::kWorkerHeartbeat, hb, "worker-a", 0.5);
    log.put(ch::kPlanResult, result, "worker-a", 0.6);
    grtc_msgs::plan_result_t dup = result;
    dup.header = {"worker-a", 3, kT0 + 600000};  // the datagram just written, again
    log.raw(ch::kPlanResult, encode(dup), 0.61);
    grtc_msgs::plan_cancel_t cancel{};
    cancel.session_id = "s1", cancel.request_id = "s1/0/reach/1", cancel.worker_id = "worker-b", cancel.reason = "race won";
    log.put(ch::kPlanCancel, cancel, "coordinator-test", 0.7);
    grtc_msgs::action_t action{};
    action.session_id = "s1", action.action_id = 1, action.kind = grtc_msgs::action_t::KIND_REACH;
    log.put(ch::kAction, action, "console-test", 0.8);
    grtc_msgs::exec_request_t exec{};
    exec.session_id = "s1", exec.exec_id = "s1/exec/1", exec.label = "reach", exec.start_state_id = 1;
    exec.num_controls = result.num_controls, exec.controls = result.controls, exec.durations_s = result.durations_s;
    log.put(ch::kExecRequest, exec, "coordinator-test", 0.9);
    grtc_msgs::exec_status_t running{};
    running.session_id = "s1", running.exec_id = exec.exec_id, running.state = grtc_msgs::exec_status_t::STATE_RUNNING;
    running.controls_total = exec.num_controls;
    log.put(ch::kExecStatus, running, "sim-test", 1.0);
    grtc_msgs::exec_status_t done = running;
    done.state = grtc_msgs::exec_status_t::STATE_DONE, done.controls_done = exec.num_controls, done.result_state_id = 2;
    log.put(ch::kExecStatus, done, "sim-test", 3.0);
    status.state = "succeeded", status.proposed_actions = 1, status.successful_actions = 1;
    status.session_elapsed_s = 4.5;
    log.put(ch::kSessionStatus, status, "coordinator-test", 4.0);
    return p;
  }

  static std::string* mjcf_;
  static grtc_msgs::plan_request_t* request_;
  static grtc_msgs::plan_result_t* result_;
};
std::string* ReplayTest::mjcf_ = nullptr;
grtc_msgs::plan_request_t* ReplayTest::request_ = nullptr;
grtc_msgs::plan_result_t* ReplayTest::result_ = nullptr;

bool timelineHas(const ReplayReport& r, const std::string& text) {
  for (const auto& e : r.timeline)
    if (e.text.find(text) != std::string::npos) return true;
  return false;
}

// A real scene (easy.xml, 4.5 kB of MJCF) must pass problemIn(scene_t), or no
// receiver, grtc-replay included, can use a logged scene.
TEST_F(ReplayTest, LoggedSceneIsValid) { EXPECT_EQ(msg::problemIn(sceneMessage()), ""); }

TEST_F(ReplayTest, ReplansTheRecordedRequestAndReproducesIt) {
  ReplayOptions options;
  options.replan = true;
  int callbacks = 0;
  options.on_replan = [&](const ReplanOutcome&) { ++callbacks; };
  const ReplayReport r = replayLog(writeSession("good", *result_), options);

  ASSERT_EQ(r.replans.size(), 1u);
  const ReplanOutcome& o = r.replans[0];
  EXPECT_EQ(o.status, ReplanStatus::kReproduced) << o.reason;
  EXPECT_EQ(o.request_id, "s1/0/reach/1");
  EXPECT_EQ(o.kind, "reach");
  EXPECT_EQ(o.recorded_controls, result_->num_controls);
  EXPECT_EQ(o.replanned_controls, result_->num_controls);
  EXPECT_EQ(o.max_abs_diff, 0.0);
  EXPECT_EQ(o.final_state_max_abs_diff, 0.0);
  EXPECT_EQ(callbacks, 1);
  EXPECT_EQ(r.exitCode(), kExitOk);

  // What was read, and what was skipped.
  EXPECT_EQ(r.events, 18);
  EXPECT_EQ(r.malformed, 3);
  EXPECT_EQ(r.unknown_channel, 1);
  EXPECT_EQ(r.duplicate, 1);
  EXPECT_EQ(r.requests.size(), 1u);
  EXPECT_EQ(r.results, 1);
  EXPECT_EQ(r.successes, 1);
  ASSERT_EQ(r.scenes.size(), 1u);
  EXPECT_EQ(r.scenes[0].name, "easy.xml");
  EXPECT_TRUE(r.scenes[0].id_matches);
  EXPECT_EQ(r.workers, std::vector<std::string>{"worker-a"});
  EXPECT_NEAR(r.duration_s, 4.0, 1e-9);
  EXPECT_EQ(r.outcome.state, "succeeded");
  EXPECT_TRUE(r.outcome.finished());

  // The timeline, in time order, relative to the first event.
  EXPECT_TRUE(timelineHas(r, "scene easy.xml"));
  EXPECT_TRUE(timelineHas(r, "worker worker-a appears"));
  EXPECT_TRUE(timelineHas(r, "request s1/0/reach/1: reach (action 0), worker worker-a, kpiece seed 1"));
  EXPECT_TRUE(timelineHas(r, "result s1/0/reach/1 from worker-a: success"));
  EXPECT_TRUE(timelineHas(r, "worker worker-a disappears"));
  EXPECT_TRUE(timelineHas(r, "cancel s1/0/reach/1 (worker worker-b): race won"));
  EXPECT_TRUE(timelineHas(r, "action 1 from console-test for session s1: reach the goal"));
  EXPECT_TRUE(timelineHas(r, "exec s1/exec/1 (reach): "));
  EXPECT_TRUE(timelineHas(r, "exec s1/exec/1 done: "));
  EXPECT_EQ(r.exec_requests, 1);
  EXPECT_EQ(r.exec_done, 1);
  EXPECT_EQ(r.cancels, 1);
  EXPECT_TRUE(timelineHas(r, "session s1 succeeded"));
  for (size_t i = 1; i < r.timeline.size(); ++i) EXPECT_LE(r.timeline[i - 1].t_s, r.timeline[i].t_s);
  for (const auto& e : r.timeline)
    if (e.text.find("disappears") != std::string::npos) {
      EXPECT_NEAR(e.t_s, 2.5, 1e-9);
    }

  // Per channel.
  const auto result_channel = std::find_if(r.channels.begin(), r.channels.end(),
                                           [](const ChannelStats& c) { return c.channel == ch::kPlanResult; });
  ASSERT_NE(result_channel, r.channels.end());
  EXPECT_EQ(result_channel->type, "plan_result_t");
  EXPECT_EQ(result_channel->messages, 3);
  EXPECT_EQ(result_channel->malformed, 1);
  EXPECT_EQ(result_channel->duplicate, 1);
  EXPECT_NE(statsTable(r).find("| GRTC_PLAN_RESULT | plan_result_t | 3 | 1 | 0 | 1 |"), std::string::npos)
      << statsTable(r);

  const nlohmann::json j = summaryJson(r);
  EXPECT_EQ(j["replan"]["reproduced"], 1);
  EXPECT_EQ(j["outcome"]["state"], "succeeded");
  EXPECT_EQ(j["exit_code"], 0);
}

TEST_F(ReplayTest, ATamperedPlanIsReportedAsDiffering) {
  grtc_msgs::plan_result_t tampered = *result_;
  tampered.controls[0][0] += 0.001;
  ReplayOptions options;
  options.replan = true;
  const ReplayReport r = replayLog(writeSession("tampered", tampered), options);
  ASSERT_EQ(r.replans.size(), 1u);
  EXPECT_EQ(r.replans[0].status, ReplanStatus::kDiffers);
  EXPECT_NEAR(r.replans[0].max_abs_diff, 0.001, 1e-12);
  EXPECT_EQ(r.exitCode(), kExitNoSolution);
  EXPECT_NE(replanLine(r.replans[0]).find("DIFFERS"), std::string::npos);

  tampered = *result_;
  tampered.num_controls += 1;
  tampered.controls.push_back({0, 0, 0});
  tampered.durations_s.push_back(1.0);
  const ReplayReport longer = replayLog(writeSession("longer", tampered), options);
  EXPECT_EQ(longer.replans[0].status, ReplanStatus::kDiffers);
  EXPECT_NE(longer.replans[0].reason.find("controls recorded"), std::string::npos);
}

TEST_F(ReplayTest, MarginedRequestsAreReplannedWithTheirMargins) {
  // The same reach with grasp margins: logged as a margined request, the
  // replay re-plans it with its margins and reproduces it; the same result
  // against the plain request differs (its straight path stops 8 mm earlier).
  auto scene = sim::Scene::loadString(*mjcf_, "easy.xml");
  planner::Subproblem sub = msg::subproblemOf(*request_, *scene);
  const planner::ExecutionMargins margins{0.01, 0.008, 0.003};
  planner::applyMargins(margins, sub);
  const planner::PlanResult planned = planner::solveSubproblem(scene, sub);
  ASSERT_TRUE(planned.success) << planned.failure_reason;
  const grtc_msgs::plan_result_t result = msg::resultMessageFor(planned, *request_, "worker-a");
  auto write = [&](const std::string& name, bool margined) {
    const std::string p = path(name);
    LogWriter log(p);
    log.put(ch::kScene, sceneMessage(), "sim-test", 0.0);
    if (margined)
      log.put(ch::kPlanRequestMargined, msg::marginedRequestFor(*request_, margins), "coordinator-test", 0.1);
    else
      log.put(ch::kPlanRequest, *request_, "coordinator-test", 0.1);
    log.put(ch::kPlanResult, result, "worker-a", 0.2);
    return p;
  };
  ReplayOptions options;
  options.replan = true;
  const ReplayReport r = replayLog(write("margined", true), options);
  ASSERT_EQ(r.requests.size(), 1u);
  EXPECT_EQ(r.requests[0].margins.grasp_depth_margin_m, 0.008);
  EXPECT_TRUE(timelineHas(r, "margins: shelf 0.01 m, grasp depth 0.008 m, lateral 0.003 m"));
  ASSERT_EQ(r.replans.size(), 1u);
  EXPECT_EQ(r.replans[0].status, ReplanStatus::kReproduced) << r.replans[0].reason;
  const ReplayReport plain = replayLog(write("margined_as_plain", false), options);
  ASSERT_EQ(plain.replans.size(), 1u);
  EXPECT_EQ(plain.replans[0].status, ReplanStatus::kDiffers);
}

TEST_F(ReplayTest, FailedResultsAreNotReplanned) {
  grtc_msgs::plan_result_t failed = *result_;
  failed.success = failed.exact = failed.verified = false;
  failed.failure_reason = "cancelled";
  failed.num_controls = 0, failed.controls.clear(), failed.durations_s.clear();
  failed.final_size = 0, failed.final_state.clear();
  ReplayOptions options;
  options.replan = true;
  const ReplayReport r = replayLog(writeSession("failed", failed), options);
  ASSERT_EQ(r.replans.size(), 1u);
  EXPECT_EQ(r.replans[0].status, ReplanStatus::kNotReplanned);
  EXPECT_EQ(r.replans[0].reason, "cancelled");
  EXPECT_EQ(replanLine(r.replans[0]), "s1/0/reach/1 (reach): not replanned (cancelled)");
  EXPECT_EQ(r.exitCode(), kExitNoSolution);  // nothing could be replanned
  EXPECT_TRUE(timelineHas(r, "failed (cancelled)"));
}

// With the lab key (grtc-replay --key) a log is read as the live bus reads
// it: a session status without a tag, or with one made by another key, is
// counted and not believed; without the key the forged outcome would be.
TEST_F(ReplayTest, WithTheLabKeyUnauthenticatedEventsAreCountedNotBelieved) {
  const msg::LabKey lab = msg::LabKey::generate(), other = msg::LabKey::generate();
  const std::string p = path("signed");
  {
    LogWriter log(p);
    const grtc_msgs::scene_t scene = sceneMessage();
    log.put(ch::kScene, scene, "sim-test", 0.0, &lab);
    grtc_msgs::session_status_t status{};
    status.session_id = "s1", status.scene_id = scene.scene_id, status.state = "succeeded";
    status.source = "scripted:x", status.session_budget_s = 300, status.session_elapsed_s = 4.5;
    log.put(ch::kSessionStatus, status, "coordinator-test", 1.0, &lab);
    grtc_msgs::session_status_t forged = status;
    forged.state = "failed", forged.failure_reason = "timeout";
    log.put(ch::kSessionStatus, forged, "coordinator-test", 2.0);          // no tag
    log.put(ch::kSessionStatus, forged, "coordinator-test", 3.0, &other);  // another key's tag
  }
  const ReplayReport believed = replayLog(p);
  EXPECT_FALSE(believed.authenticated);
  EXPECT_EQ(believed.unauthenticated, 0);
  EXPECT_EQ(believed.outcome.state, "failed");
  EXPECT_TRUE(summaryJson(believed)["unauthenticated"].is_null());

  ReplayOptions options;
  options.key = std::make_shared<const msg::LabKey>(lab);
  const ReplayReport r = replayLog(p, options);
  EXPECT_TRUE(r.authenticated);
  EXPECT_EQ(r.events, 4);
  EXPECT_EQ(r.unauthenticated, 2);
  EXPECT_EQ(r.accepted, 2);
  EXPECT_EQ(r.outcome.state, "succeeded");
  EXPECT_NE(summaryLine(r).find("tags checked with the lab key: 2 unauthenticated"), std::string::npos)
      << summaryLine(r);
  EXPECT_EQ(summaryJson(r)["unauthenticated"], 2);
  EXPECT_NE(statsTable(r).find("| unauthenticated |"), std::string::npos) << statsTable(r);
  EXPECT_EQ(statsTable(believed).find("unauthenticated"), std::string::npos) << statsTable(believed);
  const auto status_stats = std::find_if(r.channels.begin(), r.channels.end(),
                                         [](const ChannelStats& c) { return c.channel == ch::kSessionStatus; });
  ASSERT_NE(status_stats, r.channels.end());
  EXPECT_EQ(status_stats->unauthenticated, 2);
  EXPECT_EQ(status_stats->first_problem, "no authentication code");
}

TEST_F(ReplayTest, GarbageOnlyIsCountedNotReplanned) {
  const std::string p = path("garbage");
  {
    LogWriter log(p);
    uint64_t x = 99;
    const char* channels[] = {ch::kScene, ch::kPlanRequest, ch::kPlanResult, ch::kWorkerHeartbeat,
                              ch::kSessionStatus, ch::kExecStatus};
    for (int i = 0; i < 300; ++i) {
      Bytes b(static_cast<size_t>(i * 13 % 700));
      for (auto& v : b) {
        x = x * 6364136223846793005ull + 1442695040888963407ull;
        v = static_cast<uint8_t>(x >> 56);
      }
      log.raw(channels[i % 6], b, 0.01 * i);
    }
    log.garbage(3.5);
  }
  ReplayOptions options;
  options.replan = true;
  const ReplayReport r = replayLog(p, options);
  EXPECT_EQ(r.events, 304);
  EXPECT_EQ(r.malformed + r.invalid, 303);
  EXPECT_EQ(r.unknown_channel, 1);
  EXPECT_EQ(r.accepted, 0);
  EXPECT_TRUE(r.timeline.empty());
  EXPECT_TRUE(r.replans.empty());
  EXPECT_EQ(r.exitCode(), kExitNoSolution);
  EXPECT_FALSE(summaryLine(r).empty());
  EXPECT_EQ(replayLog(p).exitCode(), kExitOk);  // without --replan: read, nothing more
}

TEST_F(ReplayTest, MissingOrForeignFilesAreBadInput) {
  EXPECT_THROW(replayLog(testing::TempDir() + "/no_such_log.lcm"), InputError);
  EXPECT_THROW(replayLog(testing::TempDir()), InputError);  // a directory
  const std::string text = testing::TempDir() + "/replay_not_a_log.txt";
  std::ofstream(text) << "this is not an LCM log\n";
  try {
    replayLog(text);
    FAIL() << "no exception";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find(text), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace grtc::replay
