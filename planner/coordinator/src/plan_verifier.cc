#include "grtc/coordinator/plan_verifier.h"

#include <fmt/format.h>
#include <spdlog/spdlog.h>

namespace grtc::coordinator {

PlanVerifier::PlanVerifier(std::shared_ptr<const sim::Scene> scene)
    : world_(std::move(scene)), thread_([this] { loop(); }) {}

PlanVerifier::~PlanVerifier() {
  {
    std::lock_guard<std::mutex> lock(mutex_);
    stop_ = true;
  }
  cv_.notify_all();
  thread_.join();
}

void PlanVerifier::submit(std::string label, sim::Snapshot start, planner::Plan plan, planner::WorldGoalTest goal,
                          sim::Snapshot expected, sim::ValidityLimits limits) {
  std::lock_guard<std::mutex> lock(mutex_);
  jobs_.push_back({std::move(label), std::move(start), std::move(plan), std::move(goal), std::move(expected), limits});
  cv_.notify_all();
}

std::string PlanVerifier::waitAll() {
  std::unique_lock<std::mutex> lock(mutex_);
  cv_.wait(lock, [this] { return jobs_.empty() && !busy_; });
  std::string out;
  std::swap(out, failure_);
  return out;
}

void PlanVerifier::loop() {
  std::unique_lock<std::mutex> lock(mutex_);
  for (;;) {
    cv_.wait(lock, [this] { return stop_ || !jobs_.empty(); });
    if (stop_) return;
    Job job = std::move(jobs_.front());
    jobs_.pop_front();
    busy_ = true;
    lock.unlock();
    world_.setLimits(job.limits);
    const planner::Resimulation r = planner::resimulate(world_, job.start, job.plan, job.goal);
    std::string why;
    if (!r.valid)
      why = fmt::format("{}", sim::violationName(r.violation));
    else if (!r.goal_reached)
      why = "goal_not_reached";
    else if (r.final_state != job.expected)
      why = "end_state_differs_from_worker";
    lock.lock();
    busy_ = false;
    if (!why.empty() && failure_.empty()) failure_ = job.label + ": " + why;
    if (!why.empty()) spdlog::warn("re-simulation of {} failed here: {}", job.label, why);
    cv_.notify_all();
  }
}

}  // namespace grtc::coordinator
