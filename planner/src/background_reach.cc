#include "grtc/planner/background_reach.h"

namespace grtc::planner {

void ThreadedBackgroundReach::start(const Subproblem& sub) {
  stop();
  auto cancel = std::make_shared<std::atomic<bool>>(false);
  cancel_ = cancel;
  Subproblem mine = sub;
  mine.config.on_progress = nullptr;  // the session's display shows its own phase
  std::function<bool()> outer = sub.config.should_stop;
  mine.config.should_stop = [cancel, outer] { return *cancel || (outer && outer()); };
  thread_ = std::thread([this, mine = std::move(mine), cancel] {
    PlanResult r = solver_.solve(mine);
    std::lock_guard<std::mutex> lock(mutex_);
    planning_time_s_ += r.planning_time_s;
    // A plan found just as start() or stop() cancelled it is for a state
    // the session has left: dropped.
    if (!r.success || *cancel) return;
    found_ = BackgroundPlan{mine.start, std::move(r)};
    ready_ = true;
  });
}

std::optional<BackgroundPlan> ThreadedBackgroundReach::take() {
  std::lock_guard<std::mutex> lock(mutex_);
  std::optional<BackgroundPlan> out;
  std::swap(out, found_);
  ready_ = false;
  return out;
}

void ThreadedBackgroundReach::stop() {
  if (cancel_) *cancel_ = true;
  if (thread_.joinable()) thread_.join();
  std::lock_guard<std::mutex> lock(mutex_);
  found_.reset();
  ready_ = false;
}

double ThreadedBackgroundReach::planningTime() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return planning_time_s_;
}

}  // namespace grtc::planner
