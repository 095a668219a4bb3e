// The remote solver's state machine on a FakeClock, its workers played by
// heartbeats and results: dispatch, the resend of a request a worker never
// acknowledged, failover of a dead worker's seed, racing (the first exact
// result wins, the others are cancelled), budgets, the reach beside the
// actions. No threads, no bus: each step says what it would publish.
#include "grtc/coordinator/remote_solve.h"

#include <gtest/gtest.h>

#include "coordinator/test_messages.h"
#include "grtc/messaging/channels.h"

namespace grtc::coordinator {
namespace {

using grtc_msgs::plan_cancel_t;
using grtc_msgs::plan_request_t;
using test::heartbeat;
namespace ch = msg::channel;

constexpr const char* kSession = "s-1";

std::vector<plan_request_t> requestsIn(const SolveStep& s) {
  std::vector<plan_request_t> out;
  for (const SolveMessage& m : s.publish)
    if (const auto* r = std::get_if<plan_request_t>(&m.message)) {
      EXPECT_EQ(m.channel, ch::kPlanRequest);
      out.push_back(*r);
    }
  return out;
}

std::vector<plan_cancel_t> cancelsIn(const SolveStep& s) {
  std::vector<plan_cancel_t> out;
  for (const SolveMessage& m : s.publish)
    if (const auto* c = std::get_if<plan_cancel_t>(&m.message)) {
      EXPECT_EQ(m.channel, ch::kPlanCancel);
      out.push_back(*c);
    }
  return out;
}

class RemoteSolveTest : public ::testing::Test {
 protected:
  void beat(const std::string& worker, bool busy = false, const std::string& request = "") {
    (void)workers.onHeartbeat(heartbeat(worker, busy, request, busy ? kSession : ""), clock.now());
  }
  RemoteSolve& solver(int race = 1, bool beside = false, double resend_after_s = 1.0) {
    SolveSettings s;
    s.session_id = kSession;
    s.race = race;
    s.beside = beside;
    s.resend_after_s = resend_after_s;
    s.verbose = false;
    solve.emplace(workers, s, counter);
    return *solve;
  }

  FakeClock clock;
  WorkerRegistry workers{kSession, 1.0, false};
  std::atomic<int> counter{0};
  std::optional<RemoteSolve> solve;
  const planner::Subproblem sub = test::reachSubproblem();
};

TEST_F(RemoteSolveTest, ARequestTheWorkerNeverAcknowledgedIsSentAgain) {
  beat("worker-a");
  RemoteSolve& s = solver(1, false, /*resend_after_s=*/0.5);
  s.start(sub, "scene-1", 3, clock.now());
  const std::vector<plan_request_t> first = requestsIn(s.step(clock.now()));
  ASSERT_EQ(first.size(), 1u);
  EXPECT_EQ(first[0].worker_id, "worker-a");
  EXPECT_EQ(first[0].request_id, "s-1/a0/reach/1");
  EXPECT_EQ(first[0].seed, 7);
  EXPECT_EQ(first[0].scene_id, "scene-1");
  EXPECT_EQ(first[0].start_state_id, 3);

  // The datagram was lost: the worker's heartbeats say it is idle.
  clock.advanceSeconds(0.4);
  beat("worker-a");
  EXPECT_TRUE(s.step(clock.now()).publish.empty()) << "too soon to resend";
  clock.advanceSeconds(0.2);
  const SolveStep again = s.step(clock.now());
  const std::vector<plan_request_t> resent = requestsIn(again);
  ASSERT_EQ(resent.size(), 1u) << "a heartbeat after the send did not acknowledge it";
  EXPECT_EQ(resent[0].request_id, first[0].request_id) << "the same request (workers take it as one)";
  EXPECT_EQ(resent[0].seed, first[0].seed);
  EXPECT_FALSE(again.outcome.has_value());
  // Another only once a heartbeat after this send says it was not seen.
  clock.advanceSeconds(0.55);
  EXPECT_TRUE(s.step(clock.now()).publish.empty()) << "no heartbeat since the resend";
  beat("worker-a");
  EXPECT_EQ(requestsIn(s.step(clock.now())).size(), 1u);

  // Acknowledged: never again.
  beat("worker-a", true, first[0].request_id);
  clock.advanceSeconds(0.9);
  beat("worker-a", true, first[0].request_id);
  EXPECT_TRUE(s.step(clock.now()).publish.empty());
}

// Loss (issue 14 §2): the worker planned the request (its heartbeat said so)
// and is idle again, but its result was lost. The request goes again (the
// worker answers a repeat with the result it remembers) and the resent result
// wins; counted as a resend.
TEST_F(RemoteSolveTest, ALostResultIsAskedForAgain) {
  beat("worker-a");
  RemoteSolve& s = solver(1, false, /*resend_after_s=*/0.5);
  s.start(sub, "scene-1", 3, clock.now());
  const std::vector<plan_request_t> first = requestsIn(s.step(clock.now()));
  ASSERT_EQ(first.size(), 1u);
  clock.advanceSeconds(0.1);
  beat("worker-a", true, first[0].request_id);  // acknowledged: planning
  EXPECT_TRUE(s.step(clock.now()).publish.empty());
  clock.advanceSeconds(0.2);
  beat("worker-a");  // idle: it answered, the answer did not arrive
  const std::vector<plan_request_t> again = requestsIn(s.step(clock.now()));
  ASSERT_EQ(again.size(), 1u) << "at the first idle heartbeat, 0.3 s after the send";
  EXPECT_EQ(again[0].request_id, first[0].request_id);
  EXPECT_EQ(s.resends(), 1);
  clock.advanceSeconds(0.2);
  beat("worker-a");
  EXPECT_TRUE(s.step(clock.now()).publish.empty()) << "at most every heartbeat period";
  clock.advanceSeconds(0.1);
  beat("worker-a");  // lost again
  ASSERT_EQ(requestsIn(s.step(clock.now())).size(), 1u);
  EXPECT_EQ(s.resends(), 2);
  s.onResult(test::result(kSession, first[0].request_id, "worker-a", true));
  const SolveStep won = s.step(clock.now());
  ASSERT_TRUE(won.outcome.has_value());
  EXPECT_TRUE(won.outcome->success);
}

// A cancel that does not reach the worker: while its heartbeat still says it
// plans the cancelled request, the cancel goes again (at most once a second,
// WorkerRegistry::kMaxCancelResends times).
TEST_F(RemoteSolveTest, ALostCancelIsSentAgainWhileTheWorkerStillPlans) {
  beat("worker-a");
  beat("worker-b");
  RemoteSolve& s = solver(/*race=*/2);
  s.start(sub, "scene-1", 3, clock.now());
  const std::vector<plan_request_t> sent = requestsIn(s.step(clock.now()));
  ASSERT_EQ(sent.size(), 2u);
  beat("worker-a", true, sent[0].request_id);
  beat("worker-b", true, sent[1].request_id);
  s.onResult(test::result(kSession, sent[0].request_id, sent[0].worker_id, true));
  const SolveStep won = s.step(clock.now());
  ASSERT_TRUE(won.outcome.has_value());
  const std::vector<plan_cancel_t> cancels = cancelsIn(won);
  ASSERT_EQ(cancels.size(), 1u);
  EXPECT_EQ(cancels[0].request_id, sent[1].request_id);
  // Lost: the loser keeps planning it.
  const auto loser = heartbeat(sent[1].worker_id, true, sent[1].request_id, kSession);
  clock.advanceSeconds(0.5);
  EXPECT_FALSE(workers.onHeartbeat(loser, clock.now()).has_value()) << "too soon";
  clock.advanceSeconds(0.6);
  const std::optional<plan_cancel_t> again = workers.onHeartbeat(loser, clock.now());
  ASSERT_TRUE(again.has_value());
  EXPECT_EQ(again->request_id, sent[1].request_id);
  EXPECT_EQ(again->worker_id, sent[1].worker_id);
  EXPECT_FALSE(workers.onHeartbeat(loser, clock.now()).has_value()) << "once a second";
  for (int i = 0; i < 10; ++i) {
    clock.advanceSeconds(1.1);
    (void)workers.onHeartbeat(loser, clock.now());
  }
  EXPECT_EQ(workers.cancelsResent(), WorkerRegistry::kMaxCancelResends) << "bounded";
  // The winner, idle or busy with something else, is never cancelled.
  EXPECT_FALSE(workers.onHeartbeat(heartbeat(sent[0].worker_id, true, "s-1/a1/push/9", kSession), clock.now()));
}

TEST_F(RemoteSolveTest, ADeadWorkersSeedGoesToAnotherWorkerWithWhatIsLeftOfTheBudget) {
  beat("worker-a");
  RemoteSolve& s = solver();
  s.start(sub, "scene-1", 0, clock.now());
  const std::vector<plan_request_t> first = requestsIn(s.step(clock.now()));
  ASSERT_EQ(first.size(), 1u);
  ASSERT_EQ(first[0].worker_id, "worker-a");
  beat("worker-a", true, first[0].request_id);
  clock.advanceSeconds(0.5);
  beat("worker-b");  // comes up while worker-a plans
  EXPECT_TRUE(s.step(clock.now()).publish.empty()) << "worker-a is alive: nothing moves";

  // worker-a falls silent; worker-b keeps heartbeating.
  clock.advanceSeconds(0.6);
  beat("worker-b");
  const SolveStep moved = s.step(clock.now());
  const std::vector<plan_request_t> second = requestsIn(moved);
  ASSERT_EQ(second.size(), 1u);
  EXPECT_EQ(second[0].worker_id, "worker-b");
  EXPECT_EQ(second[0].seed, first[0].seed) << "the dead worker's seed";
  EXPECT_NE(second[0].request_id, first[0].request_id);
  EXPECT_NEAR(second[0].time_limit_s, 5.0 - 1.1, 1e-9);
  EXPECT_FALSE(moved.outcome.has_value());

  // worker-b's plan is the outcome; worker-a's late answer changes nothing.
  s.onResult(test::result(kSession, first[0].request_id, "worker-a", true));
  s.onResult(test::result(kSession, second[0].request_id, "worker-b", true));
  const SolveStep done = s.step(clock.now());
  ASSERT_TRUE(done.outcome.has_value());
  EXPECT_TRUE(done.outcome->success);
  EXPECT_EQ(done.outcome->result.worker_id, "worker-b");
  EXPECT_NEAR(done.outcome->planning_time_s, 1.1, 1e-9);
  EXPECT_FALSE(s.active());
}

TEST_F(RemoteSolveTest, RacingTheFirstExactResultWinsAndTheOthersAreCancelled) {
  for (const char* id : {"worker-a", "worker-b", "worker-c"}) beat(id);
  RemoteSolve& s = solver(/*race=*/3);
  s.start(sub, "scene-1", 0, clock.now());
  const std::vector<plan_request_t> sent = requestsIn(s.step(clock.now()));
  ASSERT_EQ(sent.size(), 3u);
  EXPECT_EQ(sent[0].seed, 7);
  EXPECT_EQ(sent[1].seed, 7 + 1000003);
  EXPECT_EQ(sent[2].seed, 7 + 2 * 1000003);
  EXPECT_EQ(sent[0].worker_id, "worker-a");
  EXPECT_EQ(sent[1].worker_id, "worker-b");
  EXPECT_EQ(sent[2].worker_id, "worker-c");

  // worker-a finds nothing: the race goes on.
  s.onResult(test::result(kSession, sent[0].request_id, "worker-a", false));
  SolveStep step = s.step(clock.now());
  EXPECT_FALSE(step.outcome.has_value());
  EXPECT_TRUE(step.publish.empty());
  // A result of another session, and one whose end state has the wrong size, do not win.
  s.onResult(test::result("other-session", sent[1].request_id, "worker-b", true));
  s.onResult(test::result(kSession, sent[2].request_id, "worker-c", true, /*final_size=*/3));
  step = s.step(clock.now());
  EXPECT_FALSE(step.outcome.has_value());
  // worker-b's plan wins; nothing of worker-a or worker-c is left to cancel.
  beat("worker-a");
  s.onResult(test::result(kSession, sent[1].request_id, "worker-b", true));
  step = s.step(clock.now());
  ASSERT_TRUE(step.outcome.has_value());
  EXPECT_TRUE(step.outcome->success);
  EXPECT_EQ(step.outcome->result.request_id, sent[1].request_id);
  EXPECT_TRUE(cancelsIn(step).empty());
  EXPECT_EQ(workers.freeWorkers(clock.now()).size(), 3u) << "every worker released";
}

TEST_F(RemoteSolveTest, TheWinnerCancelsTheAttemptsStillPlanning) {
  for (const char* id : {"worker-a", "worker-b"}) beat(id);
  RemoteSolve& s = solver(/*race=*/2);
  s.start(sub, "scene-1", 0, clock.now());
  const std::vector<plan_request_t> sent = requestsIn(s.step(clock.now()));
  ASSERT_EQ(sent.size(), 2u);
  s.onResult(test::result(kSession, sent[1].request_id, "worker-b", true));
  const SolveStep step = s.step(clock.now());
  ASSERT_TRUE(step.outcome.has_value());
  EXPECT_EQ(step.outcome->result.worker_id, "worker-b");
  const std::vector<plan_cancel_t> cancels = cancelsIn(step);
  ASSERT_EQ(cancels.size(), 1u);
  EXPECT_EQ(cancels[0].request_id, sent[0].request_id);
  EXPECT_EQ(cancels[0].worker_id, "worker-a");
  EXPECT_EQ(cancels[0].reason, "race won by worker-b");
  // The next subproblem prefers the worker this one did not use... both were
  // used here, so the order is by id.
  EXPECT_EQ(workers.freeWorkers(clock.now()), (std::vector<std::string>{"worker-a", "worker-b"}));
}

TEST_F(RemoteSolveTest, TheBudgetAndGraceEndItAndCancelWhatIsInFlight) {
  beat("worker-a");
  RemoteSolve& s = solver();
  s.start(sub, "scene-1", 0, clock.now());
  const std::vector<plan_request_t> sent = requestsIn(s.step(clock.now()));
  ASSERT_EQ(sent.size(), 1u);
  for (int i = 0; i < 32; ++i) {  // 8 s: the budget (5 s) and the grace (3 s)
    clock.advanceSeconds(0.25);
    beat("worker-a", true, sent[0].request_id);
    ASSERT_FALSE(s.step(clock.now()).outcome.has_value()) << "at " << 0.25 * (i + 1) << " s";
  }
  clock.advanceSeconds(0.01);
  const SolveStep end = s.step(clock.now());
  ASSERT_TRUE(end.outcome.has_value());
  EXPECT_FALSE(end.outcome->success);
  EXPECT_EQ(end.outcome->failure_reason, "timeout");
  const std::vector<plan_cancel_t> cancels = cancelsIn(end);
  ASSERT_EQ(cancels.size(), 1u);
  EXPECT_EQ(cancels[0].request_id, sent[0].request_id);
}

TEST_F(RemoteSolveTest, NoWorkerAtAllEndsItWhenTheBudgetIsGone) {
  RemoteSolve& s = solver();
  s.start(sub, "scene-1", 0, clock.now());
  EXPECT_FALSE(s.step(clock.now()).outcome.has_value());
  clock.advanceSeconds(4.96);
  const SolveStep end = s.step(clock.now());
  ASSERT_TRUE(end.outcome.has_value());
  EXPECT_EQ(end.outcome->failure_reason, "no_worker");
}

TEST_F(RemoteSolveTest, AbortCancelsEverythingInFlight) {
  for (const char* id : {"worker-a", "worker-b"}) beat(id);
  RemoteSolve& s = solver(2);
  s.start(sub, "scene-1", 0, clock.now());
  ASSERT_EQ(requestsIn(s.step(clock.now())).size(), 2u);
  const SolveStep end = s.abort("cancelled", clock.now());
  ASSERT_TRUE(end.outcome.has_value());
  EXPECT_EQ(end.outcome->failure_reason, "cancelled");
  EXPECT_EQ(cancelsIn(end).size(), 2u);
  EXPECT_TRUE(s.step(clock.now()).publish.empty()) << "over";
}

TEST_F(RemoteSolveTest, BesideTheActionsOneWorkerAndOnlyWhileAnotherIsLeft) {
  for (const char* id : {"worker-a", "worker-b"}) beat(id);
  RemoteSolve& s = solver(/*race=*/2, /*beside=*/true);
  s.start(sub, "scene-1", 0, clock.now());
  ASSERT_EQ(requestsIn(s.step(clock.now())).size(), 1u) << "race 1 beside the actions";
  clock.advanceSeconds(0.8);
  beat("worker-a", true, "s-1/a0/reach/1");
  clock.advanceSeconds(0.3);  // worker-b silent for 1.1 s
  const SolveStep end = s.step(clock.now());
  ASSERT_TRUE(end.outcome.has_value());
  EXPECT_EQ(end.outcome->failure_reason, "no_spare_worker");
  EXPECT_EQ(cancelsIn(end).size(), 1u);
}

TEST_F(RemoteSolveTest, ProgressOfThePendingAttempt) {
  beat("worker-a");
  RemoteSolve& s = solver();
  s.start(sub, "scene-1", 0, clock.now());
  const std::vector<plan_request_t> sent = requestsIn(s.step(clock.now()));
  ASSERT_EQ(sent.size(), 1u);
  EXPECT_FALSE(s.step(clock.now()).progress.has_value());
  grtc_msgs::plan_progress_t p{};
  p.session_id = kSession;
  p.request_id = sent[0].request_id;
  p.worker_id = "worker-a";
  p.propagations = 40;
  p.tree_motions = 30;
  s.onProgress(p);
  clock.advanceSeconds(0.5);
  const SolveStep step = s.step(clock.now());
  ASSERT_TRUE(step.progress.has_value());
  EXPECT_NEAR(step.progress->elapsed_s, 0.5, 1e-9);
  EXPECT_EQ(step.progress->budget_s, 5.0);
  EXPECT_EQ(step.progress->propagations, 40);
  EXPECT_EQ(step.progress->tree_motions, 30);
}

}  // namespace
}  // namespace grtc::coordinator
