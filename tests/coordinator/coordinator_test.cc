// The whole coordinator on a MemoryBus and a FakeClock, the state server and
// one worker played by the test with typed messages (the worker's plans are
// the planning core's, solved here). The session's own threads run; the
// clock moves only when the test says, so waits and resends are exact.
#include "grtc/coordinator/coordinator.h"

#include <gtest/gtest.h>
#include <unistd.h>

#include <atomic>
#include <chrono>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <functional>
#include <map>
#include <sstream>

#include "coordinator/test_messages.h"
#include "grtc/common/errors.h"
#include "grtc/coordinator/console_source.h"
#include "grtc/coordinator/remote_solver.h"
#include "grtc/messaging/channels.h"
#include "grtc/messaging/convert.h"
#include "grtc/messaging/memory_bus.h"
#include "grtc_msgs/session_status_t.hpp"

namespace grtc::coordinator {
namespace {

namespace ch = msg::channel;
namespace fs = std::filesystem;
using grtc_msgs::exec_status_t;

constexpr const char* kSession = "s-test";
constexpr const char* kWorker = "worker-a";
constexpr const char* kCoordinatorId = "coordinator-test";

std::string readFile(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

class CoordinatorTest : public ::testing::Test {
 protected:
  void SetUp() override {
    mjcf_ = readFile(std::string(GRTC_SOURCE_DIR) + "/scenes/easy.xml");
    ASSERT_FALSE(mjcf_.empty());
    scene_id_ = msg::sceneIdOf(mjcf_);
    scene_ = sim::Scene::loadString(mjcf_, "easy");
    start_ = sim::World(scene_).snapshot();
    dir_ = fs::path(testing::TempDir()) /
           ("grtc_coordinator_" + std::to_string(getpid()) + "_" +
            ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::create_directories(dir_);
    subs_.push_back(system_.subscribe<grtc_msgs::plan_request_t>(
        ch::kPlanRequest, [this](const auto& m) { requests_.push_back(m); }));
    subs_.push_back(system_.subscribe<grtc_msgs::plan_cancel_t>(ch::kPlanCancel, [this](const auto& m) {
      if (m.header.sender_id == kCoordinatorId) cancels_.push_back(m);
    }));
    subs_.push_back(system_.subscribe<grtc_msgs::exec_request_t>(
        ch::kExecRequest, [this](const auto& m) { execs_.push_back(m); }));
    subs_.push_back(system_.subscribe<grtc_msgs::session_status_t>(
        ch::kSessionStatus, [this](const auto& m) { statuses_.push_back(m); }));
  }

  void TearDown() override {
    coordinator_.reset();
    std::error_code ec;
    if (!HasFailure()) fs::remove_all(dir_, ec);
  }

  CoordinatorConfig config() {
    CoordinatorConfig c;
    c.source = "none";  // one reach from the start
    c.session_id = kSession;
    c.log_dir = dir_.string();
    c.system_wait_s = 5;
    c.verbose = std::getenv("GRTC_TEST_VERBOSE") != nullptr;
    c.session.overall_time_s = 60;
    c.session.seed = 1;
    return c;
  }
  void start(CoordinatorConfig c) { coordinator_ = std::make_unique<Coordinator>(coordinator_bus_, std::move(c), clock_); }

  // ---- the state server and the worker ----
  void publishWorld(int64_t state_id, const sim::Snapshot& state) {
    sim::World world(scene_);
    world.restore(state);
    grtc_msgs::world_state_t m = msg::worldStateOf(world, scene_id_, state_id, "simulated");
    system_.publish(ch::kWorldState, m);
  }
  void heartbeat(bool busy = false, const std::string& request_id = "") {
    grtc_msgs::worker_heartbeat_t m = test::heartbeat(kWorker, busy, request_id, busy ? kSession : "");
    system_.publish(ch::kWorkerHeartbeat, m);
  }
  void publishSystem() {
    grtc_msgs::scene_t s{};
    s.scene_id = scene_id_;
    s.name = "easy";
    s.mjcf = mjcf_;
    system_.publish(ch::kScene, s);
    publishWorld(1, start_);
    heartbeat();
  }
  /// The worker's answer: the planning core's plan for the request, its
  /// reported end state changed by `tamper` (if given).
  void answer(const grtc_msgs::plan_request_t& req, const std::function<void(grtc_msgs::plan_result_t&)>& tamper = {}) {
    const planner::PlanResult r = planner::solveSubproblem(scene_, msg::subproblemOf(req, *scene_));
    ASSERT_TRUE(r.success) << r.failure_reason;
    grtc_msgs::plan_result_t m = msg::resultMessageFor(r, req, kWorker);
    if (tamper) tamper(m);
    final_state_ = r.resim.final_state;
    system_.publish(ch::kPlanResult, m);
  }
  /// The state server executes `req` as predicted.
  void execute(const grtc_msgs::exec_request_t& req) {
    grtc_msgs::exec_status_t m = test::execStatus(kSession, req.exec_id, exec_status_t::STATE_DONE, 2);
    system_.publish(ch::kExecStatus, m);
    publishWorld(2, final_state_);
  }
  void cancel(const std::string& session_id, const std::string& request_id) {
    grtc_msgs::plan_cancel_t c{};
    c.session_id = session_id;
    c.request_id = request_id;
    c.worker_id = "";
    c.reason = "operator";
    system_.publish(ch::kPlanCancel, c);
  }

  // ---- driving ----
  /// What is on the bus, then the coordinator's step.
  void pump() {
    raw_->handleAll();
    coordinator_->step();
    raw_->handleAll();
  }
  /// Pumps until `done`, waiting for the session's threads to publish (in
  /// real time: a safety limit, never reached when all is well).
  bool pumpUntil(const std::function<bool()>& done, double limit_s = 30) {
    const auto deadline = std::chrono::steady_clock::now() + std::chrono::duration<double>(limit_s);
    for (;;) {
      pump();
      if (done()) return true;
      if (std::chrono::steady_clock::now() > deadline) return false;
      raw_->handle(2);  // a publish from another thread wakes it
    }
  }
  /// Moves the clock in steps of `step_s`, the worker heartbeating, until `done`.
  bool advanceUntil(const std::function<bool()>& done, double step_s, int max_steps) {
    for (int i = 0; i < max_steps; ++i) {
      clock_.advanceSeconds(step_s);
      heartbeat();
      if (pumpUntil([&] { return done(); }, 0.01)) return true;
    }
    return false;
  }
  bool finished() { return coordinator_->finished(); }
  /// Finished, and its last status (published after everything else of the
  /// session) has arrived.
  bool ended() {
    return finished() && !statuses_.empty() &&
           (statuses_.back().state == "succeeded" || statuses_.back().state == "failed");
  }

  FakeClock clock_;
  std::shared_ptr<msg::MemoryBus> raw_ = std::make_shared<msg::MemoryBus>();
  msg::Bus system_{raw_, "test-system", clock_};
  msg::Bus coordinator_bus_{raw_, kCoordinatorId, clock_};
  std::unique_ptr<Coordinator> coordinator_;
  std::vector<msg::Subscription> subs_;
  fs::path dir_;
  std::string mjcf_, scene_id_;
  std::shared_ptr<const sim::Scene> scene_;
  sim::Snapshot start_, final_state_;
  std::vector<grtc_msgs::plan_request_t> requests_;
  std::vector<grtc_msgs::plan_cancel_t> cancels_;
  std::vector<grtc_msgs::exec_request_t> execs_;
  std::vector<grtc_msgs::session_status_t> statuses_;
};

TEST_F(CoordinatorTest, TheSystemWaitTimesOutAsSystemUnavailable) {
  start(config());
  pump();
  ASSERT_FALSE(statuses_.empty());
  EXPECT_EQ(statuses_.back().state, "waiting");
  clock_.advanceSeconds(4.9);
  pump();
  EXPECT_FALSE(finished());
  clock_.advanceSeconds(0.11);
  pump();
  ASSERT_TRUE(finished());
  EXPECT_EQ(coordinator_->exitCode(), kExitUnavailable);
  EXPECT_EQ(coordinator_->result().failure_reason, "system_unavailable");
  clock_.advanceSeconds(0.5);  // the next status
  pump();
  EXPECT_EQ(statuses_.back().state, "failed");
  EXPECT_EQ(statuses_.back().failure_reason, "system_unavailable");
  EXPECT_TRUE(requests_.empty());
}

TEST_F(CoordinatorTest, TheSessionIdComesFromTheClocksWallTime) {
  CoordinatorConfig c = config();
  c.session_id = "";
  start(c);
  EXPECT_EQ(coordinator_->sessionId(), "s20260101-000000-" + std::to_string(getpid()));
}

TEST_F(CoordinatorTest, AReachPlannedOnAWorkerAndExecuted) {
  start(config());
  publishSystem();
  ASSERT_TRUE(pumpUntil([&] { return !requests_.empty(); })) << "no plan request";
  EXPECT_EQ(requests_[0].request_id, "s-test/a0/reach/1");
  EXPECT_EQ(requests_[0].worker_id, kWorker);
  EXPECT_EQ(requests_[0].start_state_id, 1);
  answer(requests_[0]);
  ASSERT_TRUE(pumpUntil([&] { return !execs_.empty(); })) << "nothing executed";
  EXPECT_EQ(execs_[0].exec_id, "s-test/e1");
  EXPECT_EQ(execs_[0].start_state_id, 1);
  execute(execs_[0]);
  ASSERT_TRUE(pumpUntil([&] { return ended(); }));
  const planner::SessionResult r = coordinator_->result();
  EXPECT_TRUE(r.success) << r.failure_reason;
  EXPECT_EQ(coordinator_->exitCode(), kExitOk);
  EXPECT_EQ(statuses_.back().state, "succeeded");
  EXPECT_EQ(requests_.size(), 1u);
  EXPECT_TRUE(cancels_.empty());
}

// The first request is lost on the way; the worker's heartbeats do not
// acknowledge it, so it goes again after resend_after_s (0.5 s), same id.
TEST_F(CoordinatorTest, ALostRequestIsSentAgain) {
  std::atomic<int> dropped{0};
  raw_->setDropFilter([&](const std::string& channel) { return channel == ch::kPlanRequest && dropped++ == 0; });
  start(config());
  publishSystem();
  ASSERT_TRUE(pumpUntil([&] { return dropped > 0; })) << "no plan request";
  EXPECT_TRUE(requests_.empty());
  ASSERT_TRUE(advanceUntil([&] { return !requests_.empty(); }, 0.25, 8)) << "not sent again within 2 s";
  EXPECT_EQ(requests_[0].request_id, "s-test/a0/reach/1");
  answer(requests_[0]);
  ASSERT_TRUE(pumpUntil([&] { return !execs_.empty(); }));
  execute(execs_[0]);
  ASSERT_TRUE(pumpUntil([&] { return ended(); }));
  EXPECT_TRUE(coordinator_->result().success) << coordinator_->result().failure_reason;
}

// The worker reports an end state its plan does not reach: the coordinator's
// own re-simulation catches it before anything runs.
TEST_F(CoordinatorTest, AnEndStateThatDoesNotResimulateIsRejectedAndNothingRuns) {
  start(config());
  publishSystem();
  ASSERT_TRUE(pumpUntil([&] { return !requests_.empty(); }));
  answer(requests_[0], [](grtc_msgs::plan_result_t& m) { m.final_state.back() += 1e-3; });
  ASSERT_TRUE(pumpUntil([&] { return ended(); }));
  const planner::SessionResult r = coordinator_->result();
  EXPECT_FALSE(r.success);
  EXPECT_NE(r.failure_reason.find("coordinator_verify:s-test/a0/reach/1: end_state_differs_from_worker"),
            std::string::npos)
      << r.failure_reason;
  EXPECT_TRUE(execs_.empty()) << "a plan that failed the check was executed";
  EXPECT_EQ(coordinator_->exitCode(), kExitNoSolution);
}

// Cancels that are not the operator's cancel of this session's subproblem
// change nothing: one sent before the subproblem, one for another session,
// one naming a request (a coordinator's cancel to a worker).
TEST_F(CoordinatorTest, StaleAndForeignCancelsAreIgnored) {
  start(config());
  cancel(kSession, "*");  // before the session
  pump();
  publishSystem();
  ASSERT_TRUE(pumpUntil([&] { return !requests_.empty(); }));
  cancel("another-session", "*");
  cancel(kSession, requests_[0].request_id);
  pump();
  answer(requests_[0]);  // handled after the cancels: the solver sees them first
  ASSERT_TRUE(pumpUntil([&] { return !execs_.empty(); })) << coordinator_->result().failure_reason;
  execute(execs_[0]);
  ASSERT_TRUE(pumpUntil([&] { return ended(); }));
  EXPECT_TRUE(coordinator_->result().success) << coordinator_->result().failure_reason;
  EXPECT_TRUE(cancels_.empty());
}

TEST_F(CoordinatorTest, TheOperatorsCancelStopsTheSubproblem) {
  start(config());
  publishSystem();
  ASSERT_TRUE(pumpUntil([&] { return !requests_.empty(); }));
  cancel(kSession, "*");
  ASSERT_TRUE(pumpUntil([&] { return ended(); }));
  EXPECT_NE(coordinator_->result().failure_reason.find("cancelled"), std::string::npos)
      << coordinator_->result().failure_reason;
  ASSERT_EQ(cancels_.size(), 1u);
  EXPECT_EQ(cancels_[0].request_id, requests_[0].request_id);
  EXPECT_EQ(cancels_[0].worker_id, kWorker);
  EXPECT_EQ(cancels_[0].reason, "cancelled");
  EXPECT_TRUE(execs_.empty());
}

TEST(OperatorCancel, OnlyStarForThisSessionFromSomeoneElse) {
  grtc_msgs::plan_cancel_t m{};
  m.header.sender_id = "console-1";
  m.session_id = kSession;
  m.request_id = "*";
  EXPECT_TRUE(isOperatorCancel(m, kCoordinatorId, kSession));
  EXPECT_FALSE(isOperatorCancel(m, "console-1", kSession)) << "our own";
  EXPECT_FALSE(isOperatorCancel(m, kCoordinatorId, "another-session"));
  m.request_id = "s-test/a0/reach/1";
  EXPECT_FALSE(isOperatorCancel(m, kCoordinatorId, kSession)) << "a cancel to a worker";
}

// The execution request is lost: sent again after 1 s of silence.
TEST_F(CoordinatorTest, ALostExecutionRequestIsSentAgain) {
  std::atomic<int> dropped{0};
  raw_->setDropFilter([&](const std::string& channel) { return channel == ch::kExecRequest && dropped++ == 0; });
  start(config());
  publishSystem();
  ASSERT_TRUE(pumpUntil([&] { return !requests_.empty(); }));
  answer(requests_[0]);
  ASSERT_TRUE(pumpUntil([&] { return dropped > 0; })) << "nothing executed";
  EXPECT_TRUE(execs_.empty());
  ASSERT_TRUE(advanceUntil([&] { return !execs_.empty(); }, 0.25, 8)) << "not sent again within 2 s";
  EXPECT_EQ(execs_[0].exec_id, "s-test/e1");
  execute(execs_[0]);
  ASSERT_TRUE(pumpUntil([&] { return ended(); }));
  EXPECT_TRUE(coordinator_->result().success) << coordinator_->result().failure_reason;
}

// Nobody executes: the execution times out (30 s + twice the plan's duration).
TEST_F(CoordinatorTest, AnExecutionNobodyAnswersTimesOut) {
  start(config());
  publishSystem();
  ASSERT_TRUE(pumpUntil([&] { return !requests_.empty(); }));
  answer(requests_[0]);
  ASSERT_TRUE(pumpUntil([&] { return !execs_.empty(); }));
  const size_t sent = execs_.size();
  ASSERT_TRUE(advanceUntil([&] { return ended(); }, 5.0, 30)) << "no timeout";
  EXPECT_GT(execs_.size(), sent) << "never sent again";
  EXPECT_NE(coordinator_->result().failure_reason.find("timeout"), std::string::npos)
      << coordinator_->result().failure_reason;
}

// T_overall includes the operator's time: a console session whose operator
// never acts ends when the session's clock passes T_overall, not before.
TEST_F(CoordinatorTest, AnOperatorWhoNeverActsEndsTheSessionAtTOverallOfTheClock) {
  CoordinatorConfig c = config();
  c.source = "console";
  start(c);
  publishSystem();
  ASSERT_TRUE(pumpUntil([&] { return !statuses_.empty() && statuses_.back().state == "guidance"; }));
  EXPECT_FALSE(advanceUntil([&] { return finished(); }, 1.0, 55)) << "ended before T_overall (60 s)";
  const auto real_start = std::chrono::steady_clock::now();
  ASSERT_TRUE(advanceUntil([&] { return ended(); }, 1.0, 10)) << "still waiting after T_overall";
  EXPECT_LT(std::chrono::duration<double>(std::chrono::steady_clock::now() - real_start).count(), 5.0);
  EXPECT_FALSE(coordinator_->result().success);
  EXPECT_TRUE(requests_.empty()) << "planned without an action";
}

// The operator's radius travels with the action into the session; the
// heuristic's suggestions carry the session's (d / 2), a reach none.
TEST(ConsoleSourceRadius, ActionsKeepTheirRadiusAndSuggestionsCarryTheSessions) {
  FakeClock clock;
  auto raw = std::make_shared<msg::MemoryBus>();
  msg::Bus coordinator_bus(raw, kCoordinatorId, clock), console_bus(raw, "console-test", clock);
  std::vector<grtc_msgs::action_t> suggestions;
  msg::Subscription sub = console_bus.subscribe<grtc_msgs::action_t>(
      ch::kSuggestion, [&](const grtc_msgs::action_t& m) { suggestions.push_back(m); });
  std::atomic<bool> stop{false};
  ConsoleSource source(coordinator_bus, clock, kSession, 1, 60.0, 0.07, stop, false);
  auto scene = sim::Scene::loadFile(std::string(GRTC_SOURCE_DIR) + "/scenes/bench/scene_02.xml");
  sim::World world(scene);

  grtc_msgs::action_t push{};
  push.header = {"console-test", 1, 1};
  push.session_id = kSession;
  push.action_id = 1;
  push.kind = grtc_msgs::action_t::KIND_PUSH;
  push.object = "obj_2";
  push.target_x = 1.487, push.target_y = -0.148;
  push.target_radius = 0.15;
  source.onAction(push);
  const std::optional<planner::HighLevelAction> a = source.next(world, {});
  ASSERT_TRUE(a);
  EXPECT_EQ(a->object, "obj_2");
  ASSERT_TRUE(a->target_radius_m);
  EXPECT_DOUBLE_EQ(*a->target_radius_m, 0.15);

  raw->handleAll();
  ASSERT_FALSE(suggestions.empty()) << "next() suggests before it waits";
  const grtc_msgs::action_t& s = suggestions.back();
  EXPECT_DOUBLE_EQ(s.target_radius, s.kind == grtc_msgs::action_t::KIND_PUSH ? 0.07 : 0.0);
}

}  // namespace
}  // namespace grtc::coordinator

namespace grtc::coordinator {
namespace {

// Loss (issue 14 §2): the executor's RUNNING arrives, its DONE is lost. Once
// the executor has been silent (it reports a running execution at least once
// a second) the coordinator sends the request again; the executor answers
// with the final status it remembers; the session succeeds on one execution.
TEST_F(CoordinatorTest, ALostFinalStatusIsAskedForAgain) {
  start(config());
  publishSystem();
  ASSERT_TRUE(pumpUntil([&] { return !requests_.empty(); }));
  answer(requests_[0]);
  ASSERT_TRUE(pumpUntil([&] { return !execs_.empty(); }));
  grtc_msgs::exec_status_t running = test::execStatus(kSession, execs_[0].exec_id, exec_status_t::STATE_RUNNING, 1);
  system_.publish(ch::kExecStatus, running);
  pump();
  std::atomic<bool> lose{true};
  raw_->setDropFilter([&](const std::string& channel) { return channel == ch::kExecStatus && lose.exchange(false); });
  execute(execs_[0]);  // its DONE is lost; state 2 arrives
  pump();
  ASSERT_FALSE(lose.load());
  ASSERT_TRUE(advanceUntil([&] { return execs_.size() >= 2; }, 0.25, 12)) << "not asked again within 3 s";
  EXPECT_EQ(execs_[1].exec_id, execs_[0].exec_id) << "the same execution, not a new one";
  grtc_msgs::exec_status_t done = test::execStatus(kSession, execs_[1].exec_id, exec_status_t::STATE_DONE, 2);
  system_.publish(ch::kExecStatus, done);  // the executor's remembered final status
  ASSERT_TRUE(pumpUntil([&] { return ended(); }));
  EXPECT_TRUE(coordinator_->result().success) << coordinator_->result().failure_reason;
  EXPECT_GE(coordinator_->resends().exec_requests, 1);
}

// Duplication and reordering (issue 14 §2): every datagram on the bus arrives
// twice and every third one is held back behind the next two. The test plays
// a worker and a state server that answer repeats with what they answered
// before and execute each exec id once: the session succeeds with one
// execution, from the state it was planned from.
TEST_F(CoordinatorTest, DuplicatedAndReorderedDeliveryExecutesOnceFromTheCurrentState) {
  int n = 0;
  raw_->setFaults([&](const std::string&) {
    msg::MemoryBus::Fault f;
    f.copies = 2;
    if (++n % 3 == 0) f.delay = 2;
    return f;
  });
  start(config());
  std::map<std::string, grtc_msgs::plan_result_t> answered;
  std::map<std::string, int> executed;
  int64_t state_id = 1;
  sim::Snapshot state = start_;
  size_t requests_seen = 0, execs_seen = 0;
  bool done = false;
  for (int i = 0; i < 200 && !done; ++i) {
    clock_.advanceSeconds(0.1);
    grtc_msgs::scene_t s{};
    s.scene_id = scene_id_;
    s.name = "easy";
    s.mjcf = mjcf_;
    if (i % 10 == 0) system_.publish(ch::kScene, s);
    publishWorld(state_id, state);  // periodic, as the state server does
    heartbeat();
    for (; requests_seen < requests_.size(); ++requests_seen) {
      const grtc_msgs::plan_request_t& req = requests_[requests_seen];
      auto it = answered.find(req.request_id);
      if (it == answered.end()) {
        const planner::PlanResult r = planner::solveSubproblem(scene_, msg::subproblemOf(req, *scene_));
        ASSERT_TRUE(r.success) << r.failure_reason;
        final_state_ = r.resim.final_state;
        it = answered.emplace(req.request_id, msg::resultMessageFor(r, req, kWorker)).first;
      }
      grtc_msgs::plan_result_t again = it->second;
      system_.publish(ch::kPlanResult, again);
    }
    for (; execs_seen < execs_.size(); ++execs_seen) {
      const grtc_msgs::exec_request_t& req = execs_[execs_seen];
      if (executed[req.exec_id]++ == 0) {
        ASSERT_EQ(req.start_state_id, state_id) << "executed from a state the server is not in";
        state_id = 2;
        state = final_state_;
        publishWorld(state_id, state);
      }
      grtc_msgs::exec_status_t st = test::execStatus(kSession, req.exec_id, exec_status_t::STATE_DONE, 2);
      system_.publish(ch::kExecStatus, st);
    }
    done = pumpUntil([&] { return ended(); }, 0.01);
  }
  raw_->releaseHeld();
  ASSERT_TRUE(done) << "the session did not end";
  EXPECT_TRUE(coordinator_->result().success) << coordinator_->result().failure_reason;
  ASSERT_EQ(executed.size(), 1u) << "one execution";
  EXPECT_EQ(executed.begin()->first, "s-test/e1");
  EXPECT_GT(coordinator_bus_.counts()[ch::kWorldState].duplicate, 0) << coordinator_bus_.countsSummary();
}

}  // namespace
}  // namespace grtc::coordinator
