// One execution request as a state machine on a FakeClock: resent while the
// executor says nothing, a timeout, refusals, and the outcome only once the
// state after the execution has arrived.
#include "grtc/coordinator/remote_executor.h"

#include <gtest/gtest.h>

#include "coordinator/test_messages.h"

namespace grtc::coordinator {
namespace {

using grtc_msgs::exec_status_t;
using test::execStatus;

constexpr const char* kSession = "s-1";
constexpr const char* kExec = "s-1/e1";

class RemoteExecutionTest : public ::testing::Test {
 protected:
  RemoteExecution& send(double timeout_s = 10.0) {
    grtc_msgs::exec_request_t r{};
    r.session_id = kSession;
    r.exec_id = kExec;
    r.label = "reach";
    r.start_state_id = 1;
    exec.emplace(r, predicted, timeout_s, /*resend_after_s=*/1.0, clock.now(), /*verbose=*/false);
    return *exec;
  }

  FakeClock clock;
  const sim::Snapshot predicted = sim::Snapshot(6, 0.25);
  std::optional<RemoteExecution> exec;
  std::optional<WorldAt> world = WorldAt{1, sim::Snapshot(6, 0.0)};
};

TEST_F(RemoteExecutionTest, ResentWhileTheExecutorSaysNothingThenTimesOut) {
  RemoteExecution& e = send(/*timeout_s=*/3.5);
  EXPECT_FALSE(e.step(clock.now(), world).resend.has_value());
  clock.advanceSeconds(1.01);
  ExecStep s = e.step(clock.now(), world);
  ASSERT_TRUE(s.resend.has_value());
  EXPECT_EQ(s.resend->exec_id, kExec);
  EXPECT_FALSE(s.outcome.has_value());
  clock.advanceSeconds(0.5);
  EXPECT_FALSE(e.step(clock.now(), world).resend.has_value()) << "one resend per interval";
  clock.advanceSeconds(0.6);
  EXPECT_TRUE(e.step(clock.now(), world).resend.has_value());
  clock.advanceSeconds(1.4);  // 3.51 s since the send
  s = e.step(clock.now(), world);
  ASSERT_TRUE(s.outcome.has_value());
  EXPECT_FALSE(s.outcome->ok);
  EXPECT_EQ(s.outcome->reason, "timeout");
}

TEST_F(RemoteExecutionTest, RunningIsAnAcknowledgementDoneWaitsForTheStateAfterIt) {
  RemoteExecution& e = send();
  e.onStatus(execStatus(kSession, kExec, exec_status_t::STATE_RUNNING), clock.now());
  e.onStatus(execStatus("other-session", kExec, exec_status_t::STATE_REFUSED, 0, "stale_start"), clock.now());
  e.onStatus(execStatus(kSession, "s-1/e0", exec_status_t::STATE_REFUSED, 0, "stale_start"), clock.now());
  clock.advanceSeconds(1.5);
  ExecStep s = e.step(clock.now(), world);
  EXPECT_FALSE(s.resend.has_value()) << "acknowledged";
  EXPECT_FALSE(s.outcome.has_value());
  e.onStatus(execStatus(kSession, kExec, exec_status_t::STATE_DONE, /*result_state_id=*/2), clock.now());
  EXPECT_FALSE(e.step(clock.now(), world).outcome.has_value()) << "state 2 has not arrived";
  world = WorldAt{2, predicted};
  s = e.step(clock.now(), world);
  ASSERT_TRUE(s.outcome.has_value());
  EXPECT_TRUE(s.outcome->ok);
  EXPECT_EQ(s.outcome->state, predicted);
}

TEST_F(RemoteExecutionTest, FailedCarriesTheStateItLeftTheWorldIn) {
  RemoteExecution& e = send();
  e.onStatus(execStatus(kSession, kExec, exec_status_t::STATE_FAILED, 2, "robot_touches_shelf"), clock.now());
  world = WorldAt{2, sim::Snapshot(6, 0.125)};
  const ExecStep s = e.step(clock.now(), world);
  ASSERT_TRUE(s.outcome.has_value());
  EXPECT_FALSE(s.outcome->ok);
  EXPECT_EQ(s.outcome->reason, "robot_touches_shelf");
  EXPECT_EQ(s.outcome->state, world->snapshot);
}

TEST_F(RemoteExecutionTest, NoStateAfterTheExecutionWithinTheTimeout) {
  RemoteExecution& e = send(/*timeout_s=*/3.0);
  e.onStatus(execStatus(kSession, kExec, exec_status_t::STATE_DONE, 2), clock.now());
  clock.advanceSeconds(3.01);
  const ExecStep s = e.step(clock.now(), world);
  ASSERT_TRUE(s.outcome.has_value());
  EXPECT_EQ(s.outcome->reason, "no_state_after_execution");
}

TEST_F(RemoteExecutionTest, Refused) {
  RemoteExecution& e = send();
  e.onStatus(execStatus(kSession, kExec, exec_status_t::STATE_REFUSED, 0, "stale_start"), clock.now());
  const ExecStep s = e.step(clock.now(), world);
  ASSERT_TRUE(s.outcome.has_value());
  EXPECT_EQ(s.outcome->reason, "refused:stale_start");
  EXPECT_TRUE(s.outcome->state.empty());
}

// Loss (issue 14 §2): the final status is lost. The executor reports a
// running execution at least once a second; silent longer, the request goes
// again and the executor answers with the remembered final status.
TEST_F(RemoteExecutionTest, ARunningExecutionWhoseEndIsLostIsAskedAgain) {
  RemoteExecution& e = send();
  e.onStatus(execStatus(kSession, kExec, exec_status_t::STATE_RUNNING, 1), clock.now());
  clock.advanceSeconds(1.0);
  e.onStatus(execStatus(kSession, kExec, exec_status_t::STATE_RUNNING, 1), clock.now());
  clock.advanceSeconds(1.9);
  EXPECT_FALSE(e.step(clock.now(), world).resend.has_value()) << "heard 1.9 s ago";
  clock.advanceSeconds(0.2);  // silent for 2.1 s: the DONE was lost
  ExecStep s = e.step(clock.now(), world);
  ASSERT_TRUE(s.resend.has_value());
  EXPECT_EQ(s.resend->exec_id, kExec);
  EXPECT_EQ(e.resends(), 1);
  clock.advanceSeconds(1.0);
  EXPECT_FALSE(e.step(clock.now(), world).resend.has_value()) << "one resend per silence";
  e.onStatus(execStatus(kSession, kExec, exec_status_t::STATE_DONE, 2), clock.now());  // the remembered end
  world = WorldAt{2, predicted};
  s = e.step(clock.now(), world);
  ASSERT_TRUE(s.outcome.has_value());
  EXPECT_TRUE(s.outcome->ok);
  EXPECT_EQ(e.resends(), 1);
}

// The state server publishes the new state just before its final status:
// the world past the RUNNING status's state for a while means the end was
// lost; asked again without waiting for the silence.
TEST_F(RemoteExecutionTest, TheWorldMovingOnWithoutTheEndAsksAgainSooner) {
  RemoteExecution& e = send();  // resend_after_s 1.0
  e.onStatus(execStatus(kSession, kExec, exec_status_t::STATE_RUNNING, /*result_state_id=*/1), clock.now());
  clock.advanceSeconds(0.1);
  world = WorldAt{2, predicted};  // the new state; its DONE is lost
  EXPECT_FALSE(e.step(clock.now(), world).resend.has_value()) << "the DONE may be just behind it";
  clock.advanceSeconds(0.5);
  EXPECT_FALSE(e.step(clock.now(), world).resend.has_value()) << "at most every resend_after_s since the send";
  clock.advanceSeconds(0.45);  // 1.05 s since the send, 0.95 s of silence
  const ExecStep s = e.step(clock.now(), world);
  ASSERT_TRUE(s.resend.has_value());
  EXPECT_EQ(e.resends(), 1);
  // While the world keeps up with the status, nothing is sent again early.
  RemoteExecution& f = send();
  world = WorldAt{1, sim::Snapshot(6, 0.0)};
  f.onStatus(execStatus(kSession, kExec, exec_status_t::STATE_RUNNING, 1), clock.now());
  clock.advanceSeconds(1.2);
  EXPECT_FALSE(f.step(clock.now(), world).resend.has_value());
}

// Reordering: a RUNNING copy arriving after the final status does not undo it.
TEST_F(RemoteExecutionTest, ALateRunningCopyNeverUndoesTheEnd) {
  RemoteExecution& e = send();
  e.onStatus(execStatus(kSession, kExec, exec_status_t::STATE_FAILED, 2, "robot_touches_shelf"), clock.now());
  e.onStatus(execStatus(kSession, kExec, exec_status_t::STATE_RUNNING), clock.now());
  clock.advanceSeconds(5.0);
  world = WorldAt{2, predicted};
  const ExecStep s = e.step(clock.now(), world);
  EXPECT_FALSE(s.resend.has_value());
  ASSERT_TRUE(s.outcome.has_value());
  EXPECT_EQ(s.outcome->reason, "robot_touches_shelf");
}

TEST(ExecutionTimeout, GenerousForRealTimeExecutors) { EXPECT_EQ(executionTimeout(5.0), 40.0); }

}  // namespace
}  // namespace grtc::coordinator
