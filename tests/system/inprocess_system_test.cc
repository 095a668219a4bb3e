// The whole distributed system in one process (system/inprocess_system.h).
// Checks that the distributed session finds
// the library's plans, races on both workers, and takes console actions once.
#include <fmt/format.h>
#include <gtest/gtest.h>
#include <unistd.h>

#include <chrono>
#include <cstring>
#include <random>
#include <filesystem>
#include <fstream>
#include <functional>
#include <memory>
#include <set>
#include <string>
#include <vector>

#include "grtc/common/errors.h"
#include "grtc/planner/action_source_factory.h"
#include "grtc/planner/guided_session.h"
#include "grtc/replay/session_replay.h"
#include "grtc/sim/world.h"
#include "grtc_msgs/action_t.hpp"
#include "grtc_msgs/exec_status_t.hpp"
#include "system/inprocess_system.h"

namespace grtc {
namespace {

namespace fs = std::filesystem;

const std::string kSource = GRTC_SOURCE_DIR;
const std::string kScene = kSource + "/scenes/bench/scene_02.xml";
const std::string kScript = "scripted:" + kSource + "/scenes/guidance/scene_02.jsonl";
// The push of scenes/guidance/scene_02.jsonl (recorded by grtc-guide).
constexpr const char* kPushObject = "obj_2";
constexpr double kPushX = 1.4870942336888464;
constexpr double kPushY = -0.14836306608744465;

planner::GuidedConfig sessionConfig(bool try_direct = true) {
  planner::GuidedConfig g;
  g.overall_time_s = 60;
  g.pushing_time_s = 10;
  g.seed = 1;
  g.try_direct = try_direct;
  return g;
}

/// Bit-equality of two doubles (== would call -0 and 0 the same).
bool sameBits(double a, double b) { return std::memcmp(&a, &b, sizeof a) == 0; }

class InProcessSystemTest : public test::InProcessSystem {
 protected:
  void SetUp() override {
    startSystem(kScene, "grtc_inprocess");
    start_ = sim_->snapshot();
    subs_.push_back(test_bus_->subscribe<grtc_msgs::action_t>(
        msg::channel::kSuggestion, [this](const grtc_msgs::action_t& a) { suggestions_.push_back(a); }));
  }

  coordinator::CoordinatorConfig coordinatorConfig(const std::string& source, const std::string& session_id) {
    coordinator::CoordinatorConfig c;
    c.session = sessionConfig();
    c.source = source;
    c.session_id = session_id;
    c.log_dir = dir_.string();
    c.min_workers = 2;
    c.system_wait_s = 10;
    return c;
  }

  void expectGoalGraspedOnServer() {
    sim::World world(sim_->scenePtr());
    world.restore(sim_->snapshot());
    EXPECT_TRUE(world.goalReached()) << "the state server's final state (state " << sim_->stateId()
                                     << ") does not have the goal in the gripper";
    EXPECT_GT(sim_->stateId(), 1);
    EXPECT_EQ(sim_->violation(), "");
  }

  void expectSameSessionAsLibrary(const planner::GuidedConfig& session, const std::string& id);

  void expectLogWritten() {
    const std::string path = coordinator_->logPath();
    EXPECT_EQ(fs::path(path).parent_path(), dir_);
    ASSERT_TRUE(fs::exists(path)) << path;
    EXPECT_GT(fs::file_size(path), 0u) << path;
  }

  sim::Snapshot start_;
  std::vector<grtc_msgs::action_t> suggestions_;
};

// (a) Scripted guidance, race 1: the distributed session executes exactly
// the plans the library's in-process session finds.
void InProcessSystemTest::expectSameSessionAsLibrary(const planner::GuidedConfig& session, const std::string& id) {
  auto config = coordinatorConfig(kScript, id);
  config.session = session;
  config.reach_beside = false;  // probes interleaved, as the library's session does them
  startCoordinator(config);
  ASSERT_TRUE(runSession(45)) << "the session did not finish";
  const planner::SessionResult distributed = coordinator_->result();
  if (session.stop_before_reach) {
    ASSERT_TRUE(distributed.reached_reach_action) << distributed.failure_reason;
  } else {
    ASSERT_EQ(coordinator_->exitCode(), kExitOk);
    ASSERT_TRUE(distributed.success) << distributed.failure_reason;
    expectGoalGraspedOnServer();
  }
  EXPECT_EQ(distributed.proposed_actions, 1);
  EXPECT_EQ(distributed.successful_actions, 1);
  expectLogWritten();
  EXPECT_EQ(sim_bus_->badMessages() + coordinator_bus_->badMessages(), 0)
      << sim_bus_->countsSummary() << " / " << coordinator_bus_->countsSummary();

  // The library, in this process, on the same scene, start, source and config.
  auto source = planner::makeActionSource(kScript, session.seed);
  const planner::SessionResult library = planner::runGuidedSession(sim_->scenePtr(), start_, *source, session);
  EXPECT_EQ(library.success, distributed.success) << library.failure_reason;
  EXPECT_EQ(library.successful_actions, 1);
  const planner::Plan& a = distributed.executed;
  const planner::Plan& b = library.executed;
  ASSERT_FALSE(b.controls.empty());
  ASSERT_EQ(a.controls.size(), b.controls.size());
  ASSERT_EQ(a.durations_s.size(), b.durations_s.size());
  for (size_t i = 0; i < a.controls.size(); ++i) {
    EXPECT_TRUE(sameBits(a.controls[i].vx, b.controls[i].vx) && sameBits(a.controls[i].vy, b.controls[i].vy) &&
                sameBits(a.controls[i].wz, b.controls[i].wz) && sameBits(a.durations_s[i], b.durations_s[i]))
        << "control " << i << ": distributed (" << a.controls[i].vx << ", " << a.controls[i].vy << ", "
        << a.controls[i].wz << ") for " << a.durations_s[i] << " s, library (" << b.controls[i].vx << ", "
        << b.controls[i].vy << ", " << b.controls[i].wz << ") for " << b.durations_s[i] << " s";
  }
  // The state server executed what the library predicted.
  EXPECT_EQ(sim_->snapshot(), library.final_state);
  EXPECT_EQ(distributed.final_state, library.final_state);
}

TEST_F(InProcessSystemTest, ScriptedSessionEqualsInProcessSession) {
  expectSameSessionAsLibrary(sessionConfig(), "inproc-scripted");
}

// Straight paths off, so that the approach and the push come from KPIECE's
// sampling on the workers: still the library's plans bit for bit. (The
// session stops at the reach: a sampled reach on this scene takes minutes.)
TEST_F(InProcessSystemTest, SampledPushEqualsInProcessPush) {
  planner::GuidedConfig session = sessionConfig(false);
  session.stop_before_reach = true;
  expectSameSessionAsLibrary(session, "inproc-sampled");
}

// (b) Race 2 with the heuristic: every subproblem goes to both workers.
TEST_F(InProcessSystemTest, RaceTwoUsesBothWorkers) {
  auto config = coordinatorConfig("heuristic", "inproc-race");
  config.race = 2;
  startCoordinator(config);
  ASSERT_TRUE(runSession(45)) << "the session did not finish";
  const planner::SessionResult r = coordinator_->result();
  ASSERT_TRUE(r.success) << r.failure_reason;
  EXPECT_EQ(coordinator_->exitCode(), kExitOk);
  expectGoalGraspedOnServer();
  expectLogWritten();

  const replay::ReplayReport report = replay::replayLog(coordinator_->logPath());
  std::set<std::string> addressed;
  std::set<std::string> reach_workers;
  for (const replay::RecordedRequest& rr : report.requests) {
    addressed.insert(rr.request.worker_id);
    if (rr.request.kind == grtc_msgs::plan_request_t::KIND_REACH) reach_workers.insert(rr.request.worker_id);
  }
  EXPECT_EQ(addressed, (std::set<std::string>{"worker-a", "worker-b"})) << report.requests.size() << " requests";
  EXPECT_EQ(reach_workers.size(), 2u) << "the reach was not raced on both workers";
  EXPECT_TRUE(report.outcome.seen);
  EXPECT_EQ(report.outcome.state, "succeeded");
  EXPECT_EQ(report.outcome.session_id, "inproc-race");
  EXPECT_EQ(report.malformed + report.invalid, 0);
}

// (b2) With two workers a worker of its own plans the reach beside the
// actions: the source below never asks to reach; its one push opens the
// straight reach, and the reach planned beside the actions from the state
// after it ends the session. The first reach goes out before the first
// approach, to the other worker: both are planned at once.
TEST_F(InProcessSystemTest, ReachPlannedBesideTheActionsOnASpareWorker) {
  const fs::path script = dir_ / "push_only.jsonl";
  std::ofstream(script) << fmt::format("{{\"action\":\"push\",\"object\":\"{}\",\"x\":{},\"y\":{}}}\n",
                                       kPushObject, kPushX, kPushY);
  startCoordinator(coordinatorConfig("scripted:" + script.string(), "inproc-beside"));
  ASSERT_TRUE(runSession(45)) << "the session did not finish";
  const planner::SessionResult r = coordinator_->result();
  ASSERT_TRUE(r.success) << r.failure_reason;
  EXPECT_TRUE(r.reached_by_background);
  EXPECT_FALSE(r.reached_by_probe);
  EXPECT_EQ(r.reach_probes, 0);
  EXPECT_GE(r.background_reaches, 2);  // from the start state, then from the state after the push
  EXPECT_EQ(r.successful_actions, 1);
  expectGoalGraspedOnServer();

  const replay::ReplayReport report = replay::replayLog(coordinator_->logPath());
  const replay::RecordedRequest* first_reach = nullptr;
  const replay::RecordedRequest* first_approach = nullptr;
  for (const replay::RecordedRequest& rr : report.requests) {
    if (rr.request.kind == grtc_msgs::plan_request_t::KIND_REACH && !first_reach) first_reach = &rr;
    if (rr.request.kind == grtc_msgs::plan_request_t::KIND_APPROACH && !first_approach) first_approach = &rr;
  }
  ASSERT_TRUE(first_reach && first_approach) << report.requests.size() << " requests";
  EXPECT_LE(first_reach->t_s, first_approach->t_s);
  EXPECT_NE(first_reach->request.worker_id, first_approach->request.worker_id);
  EXPECT_TRUE(first_reach->cancelled) << "the reach from the start state was not cancelled when the push moved on";
  EXPECT_EQ(report.outcome.state, "succeeded");
}

// (c) Actions from the console channel, each sent twice: the repeat of an
// action_id is the same action, so the session proposes exactly one push.
TEST_F(InProcessSystemTest, ConsoleActionsTakenOnce) {
  startCoordinator(coordinatorConfig("console", "inproc-console"));
  const std::string session = coordinator_->sessionId();
  ASSERT_EQ(session, "inproc-console");
  auto publishTwice = [&](grtc_msgs::action_t m) {
    for (int k = 0; k < 2; ++k) {
      grtc_msgs::action_t copy = m;
      ASSERT_TRUE(test_bus_->publish(msg::channel::kAction, copy));
    }
  };
  auto guidanceFor = [&](int action_index) {
    return [this, action_index] {
      for (const auto& s : statuses_)
        if (s.state == "guidance" && s.action_index == action_index) return true;
      return false;
    };
  };

  // The push, once the session asks for guidance.
  ASSERT_TRUE(runUntil(guidanceFor(0), 15)) << "the session never asked for guidance";
  grtc_msgs::action_t push{};
  push.session_id = session;
  push.action_id = 1;
  push.kind = grtc_msgs::action_t::KIND_PUSH;
  push.object = kPushObject;
  push.target_x = kPushX;
  push.target_y = kPushY;
  push.target_radius = 0.1;
  push.guidance_s = 0.5;
  publishTwice(push);

  // The reach, once the push is done and the session asks again.
  ASSERT_TRUE(runUntil(guidanceFor(1), 30)) << "the session did not come back for a second action";
  grtc_msgs::action_t reach{};
  reach.session_id = session;
  reach.action_id = 2;
  reach.kind = grtc_msgs::action_t::KIND_REACH;
  reach.object = "";
  reach.target_x = 0;
  reach.target_y = 0;
  reach.guidance_s = 0.25;
  publishTwice(reach);

  ASSERT_TRUE(runSession(30)) << "the session did not finish";
  const planner::SessionResult r = coordinator_->result();
  ASSERT_TRUE(r.success) << r.failure_reason;
  EXPECT_EQ(coordinator_->exitCode(), kExitOk);
  EXPECT_EQ(r.proposed_actions, 1);
  EXPECT_EQ(r.successful_actions, 1);
  ASSERT_EQ(r.actions.size(), 1u);
  EXPECT_EQ(r.actions[0].outcome.action.object, kPushObject);
  EXPECT_TRUE(r.actions[0].outcome.success) << r.actions[0].outcome.reason;
  expectGoalGraspedOnServer();
  expectLogWritten();
  ASSERT_FALSE(statuses_.empty());
  EXPECT_EQ(statuses_.back().state, "succeeded");
  EXPECT_EQ(statuses_.back().source, "console");
  // Both copies arrived (different seq): the coordinator, not the bus, dropped the repeats.
  EXPECT_EQ(coordinator_bus_->counts()[msg::channel::kAction].accepted, 4);
}

// Mixed initiative and the operator's cancel: the heuristic's suggestion is
// published while the session waits for the operator; accepting it (sending
// it back as the action) works; a cancel ("*") stops the subproblem being
// planned, the action fails as cancelled and the session asks again.
// (The session is then stopped: the scene needs that push before a reach.)
// An operator who never acts: the wait ends with T_overall, and the session
// says so ("out_of_time"; it said "source_exhausted" when the console's wait,
// timed from the coordinator's clock, ended a few ms before the session's).
TEST_F(InProcessSystemTest, ConsoleSessionWithoutOperatorRunsOutOfTime) {
  auto config = coordinatorConfig("console", "s-idle");
  config.session.overall_time_s = 1.5;
  startCoordinator(config);
  ASSERT_TRUE(runSession(15));
  const planner::SessionResult r = coordinator_->result();
  EXPECT_FALSE(r.success);
  EXPECT_EQ(r.failure_reason, "out_of_time");
  EXPECT_EQ(r.proposed_actions, 0);
  EXPECT_GE(r.total_time_s, 1.5);
  EXPECT_LT(r.total_time_s, 2.5);
}

// A grasp margin wider than this scene's gripper allows is known only once
// the scene is: the session ends as bad input (exit 2) naming the margin.
TEST_F(InProcessSystemTest, GraspMarginTheGripperCannotTakeIsBadInput) {
  auto config = coordinatorConfig(kScript, "s-wide-margin");
  config.session.margins.grasp_depth_margin_m = 0.04;
  startCoordinator(config);
  ASSERT_TRUE(runSession(15));
  const planner::SessionResult r = coordinator_->result();
  EXPECT_FALSE(r.success);
  EXPECT_EQ(r.failure_reason.rfind("bad_input: grasp depth margin 0.04 m: must be in [0, ", 0), 0u) << r.failure_reason;
  EXPECT_EQ(coordinator_->exitCode(), kExitBadInput);
}

TEST_F(InProcessSystemTest, ConsoleSuggestionAcceptedAndCancel) {
  coordinator::CoordinatorConfig config = coordinatorConfig("console", "inproc-suggest");
  config.session.sample_only = {planner::SubproblemKind::kPush};  // a push that takes a while
  config.session.planner = planner::PlannerKind::kKpiece;
  startCoordinator(config);
  const std::string session = coordinator_->sessionId();
  ASSERT_TRUE(runUntil([this] { return !suggestions_.empty(); }, 15)) << "no suggestion was published";
  grtc_msgs::action_t accepted = suggestions_.back();
  EXPECT_EQ(accepted.session_id, session);
  ASSERT_EQ(accepted.kind, grtc_msgs::action_t::KIND_PUSH) << "scene_02's first suggestion is a push";
  accepted.action_id = 1;
  ASSERT_TRUE(test_bus_->publish(msg::channel::kAction, accepted));

  // Cancel once the push is being planned.
  ASSERT_TRUE(runUntil([this] {
    return !statuses_.empty() && statuses_.back().state == "push";
  }, 20)) << "the push was never planned";
  grtc_msgs::plan_cancel_t cancel{};
  cancel.session_id = session;
  cancel.request_id = "*";
  cancel.worker_id = "";
  cancel.reason = "operator";
  ASSERT_TRUE(test_bus_->publish(msg::channel::kPlanCancel, cancel));
  const size_t before = suggestions_.size();
  ASSERT_TRUE(runUntil([&] { return suggestions_.size() > before; }, 10))
      << "the session did not come back for another action after the cancel";

  // Enough: end the session (scene_02 needs that push before a reach can work).
  coordinator_->stop();
  ASSERT_TRUE(runSession(15)) << "the session did not stop";
  const planner::SessionResult r = coordinator_->result();
  EXPECT_EQ(r.failure_reason, "cancelled");
  ASSERT_EQ(r.actions.size(), 1u);
  EXPECT_FALSE(r.actions[0].outcome.success);
  EXPECT_EQ(r.actions[0].outcome.failed_phase, "push");
  EXPECT_EQ(r.actions[0].outcome.reason, "cancelled");
  EXPECT_EQ(r.actions[0].outcome.action.object, accepted.object);
}

// Loss, duplication and reordering (issue 14 §2) on the real state server,
// workers and coordinator: 10 % of all datagrams lost, 10 % delivered twice,
// 10 % held back behind the next few (seeded, so every run draws the same
// faults for the same sequence of datagrams). The scripted session succeeds,
// every execution runs once (the server executed as many plans as the
// coordinator asked for distinct executions), none from a stale state.
TEST_F(InProcessSystemTest, LossDuplicationAndReorderingExecuteEachPlanOnce) {
  auto rng = std::make_shared<std::mt19937>(14);  // the bus keeps the filter: shared, not on the stack
  lcm_->setFaults([rng](const std::string&) {
    std::uniform_real_distribution<double> u(0, 1);
    msg::MemoryBus::Fault f;
    f.drop = u(*rng) < 0.10;
    if (u(*rng) < 0.10) f.copies = 2;
    if (u(*rng) < 0.10) f.delay = 1 + static_cast<int>(u(*rng) * 4);
    return f;
  });
  auto done_ids = std::make_shared<std::set<std::string>>();
  subs_.push_back(test_bus_->subscribe<grtc_msgs::exec_status_t>(
      msg::channel::kExecStatus, [done_ids](const grtc_msgs::exec_status_t& m) {
        if (m.state == grtc_msgs::exec_status_t::STATE_DONE) done_ids->insert(m.exec_id);
      }));
  const std::set<std::string>& exec_ids = *done_ids;
  startCoordinator(coordinatorConfig(kScript, "s-lossy"));
  ASSERT_TRUE(runSession(45)) << "the session did not finish";
  lcm_->setFaults({});
  lcm_->releaseHeld();
  const planner::SessionResult r = coordinator_->result();
  ASSERT_TRUE(r.success) << r.failure_reason << "; " << coordinator_bus_->countsSummary();
  expectGoalGraspedOnServer();
  EXPECT_EQ(sim_->stats().executed, static_cast<long long>(exec_ids.size()))
      << "executions: " << sim_->stats().executed << ", distinct exec ids done: " << exec_ids.size();
  EXPECT_EQ(sim_->stats().failed, 0);
  EXPECT_GT(coordinator_bus_->counts()[msg::channel::kWorldState].duplicate, 0) << coordinator_bus_->countsSummary();
}

}  // namespace
}  // namespace grtc
