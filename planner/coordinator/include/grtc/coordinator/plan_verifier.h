// The coordinator's own check of every plan a worker reports: re-simulated
// here, on a thread of its own, while the session goes on from the end state
// the worker reported. Execution waits for it (waitAll()), so no plan runs
// before it has re-simulated here to the very state the worker reported,
// under the rules its subproblem was planned with.
#pragma once

#include <condition_variable>
#include <deque>
#include <memory>
#include <mutex>
#include <string>
#include <thread>

#include "grtc/planner/plan.h"
#include "grtc/sim/world.h"

namespace grtc::coordinator {

class PlanVerifier {
 public:
  explicit PlanVerifier(std::shared_ptr<const sim::Scene> scene);
  /// Finishes the check running, drops those queued.
  ~PlanVerifier();
  PlanVerifier(const PlanVerifier&) = delete;
  PlanVerifier& operator=(const PlanVerifier&) = delete;

  /// Queues the check of `plan` from `start`: valid under `limits`, reaching
  /// `goal`, ending bit for bit in `expected`. `label` names it (the request id).
  void submit(std::string label, sim::Snapshot start, planner::Plan plan, planner::WorldGoalTest goal,
              sim::Snapshot expected, sim::ValidityLimits limits);

  /// Waits for everything submitted: "" if all passed, else the first failure
  /// since the last call ("<label>: <why>", why: a violation name,
  /// "goal_not_reached" or "end_state_differs_from_worker").
  std::string waitAll();

 private:
  struct Job {
    std::string label;
    sim::Snapshot start;
    planner::Plan plan;
    planner::WorldGoalTest goal;
    sim::Snapshot expected;
    sim::ValidityLimits limits;
  };
  void loop();

  sim::World world_;
  std::mutex mutex_;
  std::condition_variable cv_;
  std::deque<Job> jobs_;
  bool busy_ = false, stop_ = false;
  std::string failure_;
  std::thread thread_;  ///< last: starts once the rest exists
};

}  // namespace grtc::coordinator
