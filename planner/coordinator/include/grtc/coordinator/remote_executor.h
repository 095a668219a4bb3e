// Execution by the state server (or the robot bridge) over the bus.
//
// RemoteExecution: one exec_request_t as a state machine without threads:
// fed the executor's statuses, stepped at the clock's now with the latest
// world state, it says when to send the request again (executors take a
// repeated exec_id as the same request and answer it with its status) and
// gives the outcome: refused, done or failed once the world state after the
// execution has arrived, or "timeout" / "no_state_after_execution" after
// timeout_s. Sent again: without any status within resend_after_s (the
// request was lost), and while RUNNING once the executor has been silent for
// runningSilenceS() (its final status was lost: the executor reports a
// running execution at least once a second) or once the world state has been
// past the state the RUNNING status reported for kAheadGraceS (the state
// server publishes the new state just before the final status), at most
// every resend_after_s. A status never goes back from final to RUNNING (a
// late copy).
//
// RemoteExecutor: the session's planner::PlanExecutor over it. Nothing is
// sent before the PlanVerifier has passed every plan so far. Pipelined (the
// state server, whose physics is the planner's): execute() sends and returns
// the predicted state at once; the next execute() or settle() waits for it
// and checks the state the server reports. Not pipelined (a robot): every
// execute() waits.
#pragma once

#include <atomic>
#include <condition_variable>
#include <mutex>
#include <optional>
#include <string>

#include "grtc/common/clock.h"
#include "grtc/coordinator/plan_verifier.h"
#include "grtc/coordinator/system_view.h"
#include "grtc/messaging/bus.h"
#include "grtc/planner/subproblem.h"
#include "grtc_msgs/exec_request_t.hpp"
#include "grtc_msgs/exec_status_t.hpp"

namespace grtc::coordinator {

struct ExecStep {
  std::optional<grtc_msgs::exec_request_t> resend;  ///< publish on GRTC_EXEC_REQUEST
  std::optional<planner::ExecutionOutcome> outcome;  ///< the execution is over
};

class RemoteExecution {
 public:
  /// `request` has just been sent at `now`.
  RemoteExecution(grtc_msgs::exec_request_t request, sim::Snapshot predicted, double timeout_s,
                  double resend_after_s, Clock::time_point now, bool verbose = true);

  const grtc_msgs::exec_request_t& request() const { return request_; }
  /// Times the request was sent again.
  int resends() const { return resends_; }
  /// Silence of a RUNNING executor after which the request is sent again.
  double runningSilenceS() const;
  static constexpr double kAheadGraceS = 0.3;
  /// Statuses of other exec ids are ignored.
  void onStatus(const grtc_msgs::exec_status_t& m, Clock::time_point now);
  ExecStep step(Clock::time_point now, const std::optional<WorldAt>& world);

 private:
  grtc_msgs::exec_request_t request_;
  sim::Snapshot predicted_;
  double timeout_s_, resend_after_s_;
  Clock::time_point sent_, last_sent_;
  std::optional<Clock::time_point> last_heard_;  ///< the last status of this execution
  std::optional<Clock::time_point> ahead_since_;  ///< the world past the RUNNING status's state since
  bool verbose_;
  int resends_ = 0;
  std::optional<grtc_msgs::exec_status_t> status_;
};

/// How long an execution of `duration_s` may take: generous, the executor
/// may pace execution in real time.
double executionTimeout(double duration_s);

struct ExecutorSettings {
  std::string session_id;
  double resend_after_s = 1.0;
  bool pipeline = true;
  bool verbose = true;
};

class RemoteExecutor : public planner::PlanExecutor {
 public:
  /// `stop`: the session is being stopped (a wait ends "cancelled").
  RemoteExecutor(msg::Bus& bus, const Clock& clock, const SystemView& system, PlanVerifier& verifier,
                 ExecutorSettings settings, const std::atomic<bool>& stop);

  planner::ExecutionOutcome execute(const sim::Snapshot& start, const planner::Plan& plan,
                                    const sim::Snapshot& predicted, const std::string& label) override;
  planner::ExecutionOutcome settle() override;

  /// Bus thread: this session's statuses.
  void onStatus(const grtc_msgs::exec_status_t& m);
  /// Something the wait depends on changed (a world state, the clock).
  void wake();
  /// Exec requests sent again so far in this session.
  long long resends() const;

 private:
  planner::ExecutionOutcome waitForPending();

  msg::Bus& bus_;
  const Clock& clock_;
  const SystemView& system_;
  PlanVerifier& verifier_;
  const ExecutorSettings settings_;
  const std::atomic<bool>& stop_;
  mutable std::mutex mutex_;
  std::condition_variable changed_;
  std::optional<RemoteExecution> pending_;
  int exec_counter_ = 0;
  long long resends_ = 0;  ///< of executions no longer pending
};

}  // namespace grtc::coordinator
