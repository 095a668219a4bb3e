// The session's planner::SubproblemSolver over the bus: a blocking wrapper
// of the RemoteSolve state machine (remote_solve.h). solve() steps it at the
// clock's now whenever an event arrives (a result, progress, a heartbeat,
// the operator's cancel, the coordinator's step()) or 100 ms have passed,
// publishes what it says, hands progress to the session, and on success
// queues the winning plan with the PlanVerifier before returning the
// worker's reported end state.
//
// Threads: solve() on the session's thread (or the reach-beside thread); the
// events from the bus thread.
#pragma once

#include <atomic>
#include <condition_variable>
#include <mutex>
#include <string_view>

#include "grtc/common/clock.h"
#include "grtc/coordinator/plan_verifier.h"
#include "grtc/coordinator/remote_solve.h"
#include "grtc/coordinator/system_view.h"
#include "grtc/coordinator/worker_registry.h"
#include "grtc/messaging/bus.h"
#include "grtc/planner/subproblem.h"

namespace grtc::coordinator {

/// The operator's cancel of the subproblem being planned: request_id "*"
/// for `session_id`, from another sender than `own_sender`.
bool isOperatorCancel(const grtc_msgs::plan_cancel_t& m, std::string_view own_sender, std::string_view session_id);

/// Publishes each message of a step, in order.
void publishAll(msg::Bus& bus, std::vector<SolveMessage>& messages);

class RemoteSolver : public planner::SubproblemSolver {
 public:
  /// `stop`: the session is being stopped (every solve ends "cancelled").
  /// settings.beside: the solver of the reach beside the actions, which the
  /// operator's cancel does not concern.
  RemoteSolver(msg::Bus& bus, const Clock& clock, WorkerRegistry& workers, const SystemView& system,
               PlanVerifier& verifier, SolveSettings settings, std::atomic<int>& request_counter,
               const std::atomic<bool>& stop);

  /// "no_approach_state" without asking a worker when the approach has no
  /// state clear of the shelf; throws InputError as planner::goalFor does.
  planner::PlanResult solve(const planner::Subproblem& sub) override;

  void onResult(const grtc_msgs::plan_result_t& m);
  void onProgress(const grtc_msgs::plan_progress_t& m);
  /// Stops the subproblem being planned ("cancelled"); a cancel that comes
  /// between subproblems is not for the next one.
  void onOperatorCancel();
  /// Something the solve depends on changed (a heartbeat, the clock).
  void wake();
  /// Plan requests sent again so far (RemoteSolve::resends()).
  long long resends() const;

 private:
  msg::Bus& bus_;
  const Clock& clock_;
  const SystemView& system_;
  PlanVerifier& verifier_;
  const bool beside_;
  const std::atomic<bool>& stop_;
  mutable std::mutex mutex_;
  std::condition_variable changed_;
  RemoteSolve machine_;
  bool cancel_action_ = false;
};

}  // namespace grtc::coordinator
