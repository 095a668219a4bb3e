// One subproblem solved on worker processes, as a state machine without
// threads or waits: start() it, feed it the workers' results and progress,
// and step() it at the clock's now; each step says what to publish and,
// once, the outcome. The blocking planner::SubproblemSolver over it is
// RemoteSolver (remote_solver.h).
//
// What a step does, in order:
//  - beside the actions (settings.beside), gives up once fewer than two
//    workers are alive ("no_spare_worker": the other one plans the actions);
//  - the budget (sub.config.time_limit_s) plus a grace of messaging ends it;
//  - results: the first exact result whose end state has the start's size
//    wins; the other attempts are cancelled ("race won by <worker>");
//  - a request an alive worker did not acknowledge in its heartbeat within
//    resend_after_s (and a heartbeat came after the send) is sent again:
//    the request was lost; one the worker had and is idle again without its
//    result having arrived, at the next heartbeat (at most every
//    kLostResultResendS): the result was lost (a worker answers a repeated
//    request with the result it remembers); every cancel is told to the
//    WorkerRegistry, which sends it again while the worker still plans;
//  - a worker gone silent (WorkerRegistry) has its seed queued again;
//  - queued seeds go to free workers with what is left of the budget. The
//    first seed is the subproblem's own (race 1 plans what the in-process
//    session plans), the k-th seed + k * 1000003;
//  - progress of the first pending attempt that reported any.
#pragma once

#include <atomic>
#include <deque>
#include <map>
#include <optional>
#include <string>
#include <variant>
#include <vector>

#include "grtc/common/clock.h"
#include "grtc/coordinator/worker_registry.h"
#include "grtc/planner/subproblem.h"
#include "grtc_msgs/margined_plan_request_t.hpp"
#include "grtc_msgs/plan_cancel_t.hpp"
#include "grtc_msgs/plan_progress_t.hpp"
#include "grtc_msgs/plan_request_t.hpp"
#include "grtc_msgs/plan_result_t.hpp"

namespace grtc::coordinator {

struct SolveSettings {
  std::string session_id;
  int race = 1;                ///< attempts with distinct seeds (beside: always 1)
  bool beside = false;         ///< the reach planned beside the actions
  double resend_after_s = 1.0;
  double grace_s = 3.0;        ///< messaging and a worker's last propagation after its budget
  bool verbose = true;         ///< a log line per dispatch and result
};

/// A message to publish: a plan request (plain or with margins) or a cancel.
struct SolveMessage {
  std::string channel;
  std::variant<grtc_msgs::plan_request_t, grtc_msgs::margined_plan_request_t, grtc_msgs::plan_cancel_t> message;
};

struct SolveOutcome {
  bool success = false;
  std::string failure_reason;  ///< "timeout", "cancelled", "no_worker", a worker's reason, ...
  double planning_time_s = 0;
  grtc_msgs::plan_result_t result;  ///< success: the winning worker's result (not yet verified here)
};

struct SolveStep {
  std::vector<SolveMessage> publish;  ///< in order
  std::optional<planner::PlanningProgress> progress;
  std::optional<SolveOutcome> outcome;  ///< the solve is over
};

class RemoteSolve {
 public:
  static constexpr double kLostResultResendS = 0.25;  ///< a heartbeat period
  /// `request_counter` numbers request ids across the session's solvers.
  RemoteSolve(WorkerRegistry& workers, SolveSettings settings, std::atomic<int>& request_counter);

  /// A new subproblem (`start_state_id`: the server's id of sub.start, 0 if
  /// none); anything of an earlier one must have ended.
  void start(const planner::Subproblem& sub, std::string scene_id, int64_t start_state_id, Clock::time_point now);
  bool active() const { return active_; }

  /// Results and progress of this session's requests; others are ignored.
  void onResult(const grtc_msgs::plan_result_t& m);
  void onProgress(const grtc_msgs::plan_progress_t& m);

  SolveStep step(Clock::time_point now);
  /// Ends the solve now: every attempt in flight is cancelled with `why`.
  SolveStep abort(const std::string& why, Clock::time_point now);

  /// Request ids sent so far for this subproblem (tests, logs).
  std::vector<std::string> requestIds() const;
  /// Requests sent again (not acknowledged in time) since this object was made.
  long long resends() const { return resends_; }

 private:
  struct Attempt {
    grtc_msgs::plan_request_t request;
    std::string worker;
    Clock::time_point last_sent;
    bool acknowledged = false;  ///< a heartbeat named it: the worker had it
    bool done = false;
  };

  bool takeResults(SolveStep& out, Clock::time_point now);
  void watchWorkers(SolveStep& out, Clock::time_point now);
  void dispatch(SolveStep& out, Clock::time_point now);
  void publishRequest(SolveStep& out, const grtc_msgs::plan_request_t& request) const;
  void cancel(SolveStep& out, Attempt& a, const std::string& why, Clock::time_point now);
  void finish(SolveStep& out, const std::string& why, Clock::time_point now);
  void note(const std::string& line) const;

  WorkerRegistry& workers_;
  const SolveSettings settings_;
  std::atomic<int>& request_counter_;

  bool active_ = false;
  planner::Subproblem sub_;
  std::string scene_id_;
  int64_t start_state_id_ = 0;
  Clock::time_point t0_;
  std::deque<unsigned> seeds_;
  std::vector<Attempt> attempts_;
  std::vector<std::string> used_;
  std::string last_failure_;
  std::map<std::string, grtc_msgs::plan_result_t> results_;  ///< by request id, the first copy
  std::map<std::string, grtc_msgs::plan_progress_t> progress_;
  long long resends_ = 0;
};

}  // namespace grtc::coordinator
