#include "grtc/coordinator/remote_solver.h"

#include <chrono>
#include <variant>

#include "grtc/messaging/convert.h"

namespace grtc::coordinator {

namespace {
constexpr auto kPoll = std::chrono::milliseconds(100);  ///< a step at least this often
}  // namespace

bool isOperatorCancel(const grtc_msgs::plan_cancel_t& m, std::string_view own_sender, std::string_view session_id) {
  return m.header.sender_id != own_sender && m.request_id == "*" && m.session_id == session_id;
}

void publishAll(msg::Bus& bus, std::vector<SolveMessage>& messages) {
  for (SolveMessage& m : messages) std::visit([&](auto& typed) { bus.publish(m.channel, typed); }, m.message);
}

RemoteSolver::RemoteSolver(msg::Bus& bus, const Clock& clock, WorkerRegistry& workers, const SystemView& system,
                           PlanVerifier& verifier, SolveSettings settings, std::atomic<int>& request_counter,
                           const std::atomic<bool>& stop)
    : bus_(bus),
      clock_(clock),
      system_(system),
      verifier_(verifier),
      beside_(settings.beside),
      stop_(stop),
      machine_(workers, std::move(settings), request_counter) {}

planner::PlanResult RemoteSolver::solve(const planner::Subproblem& sub) {
  const std::shared_ptr<const sim::Scene> scene = system_.scene();
  const std::optional<planner::GoalSpec> goal = planner::goalFor(scene, sub);
  if (!goal) {
    planner::PlanResult none;
    none.failure_reason = "no_approach_state";
    return none;
  }
  std::unique_lock<std::mutex> lock(mutex_);
  if (!beside_) cancel_action_ = false;  // a cancel sent before this subproblem is not for it
  machine_.start(sub, system_.sceneId(), system_.stateIdOf(sub.start), clock_.now());
  for (;;) {
    const bool cancelled =
        stop_ || (!beside_ && cancel_action_) || (sub.config.should_stop && sub.config.should_stop());
    SolveStep step = cancelled ? machine_.abort("cancelled", clock_.now()) : machine_.step(clock_.now());
    publishAll(bus_, step.publish);
    if (step.outcome) {
      lock.unlock();
      const SolveOutcome& o = *step.outcome;
      planner::PlanResult out;
      if (!o.success) {
        out.failure_reason = o.failure_reason;
        out.planning_time_s = o.planning_time_s;
        return out;
      }
      // Never trust a plan blindly: it is re-simulated here before anything
      // executes it; meanwhile the session goes on from the end state the
      // worker reports.
      const grtc_msgs::plan_result_t& r = o.result;
      sim::Snapshot reported(r.final_state.begin(), r.final_state.end());
      verifier_.submit(r.request_id, sub.start, msg::takePlan(r), goal->reached, reported, sub.config.limits);
      out = msg::resultOf(r);
      out.resim.valid = out.resim.goal_reached = true;
      out.resim.final_state = std::move(reported);
      out.success = true;
      out.planning_time_s = o.planning_time_s;
      return out;
    }
    if (step.progress && sub.config.on_progress) {
      lock.unlock();
      sub.config.on_progress(*step.progress);
      lock.lock();
    }
    changed_.wait_for(lock, kPoll);
  }
}

void RemoteSolver::onResult(const grtc_msgs::plan_result_t& m) {
  {
    std::lock_guard<std::mutex> lock(mutex_);
    machine_.onResult(m);
  }
  changed_.notify_all();
}

void RemoteSolver::onProgress(const grtc_msgs::plan_progress_t& m) {
  {
    std::lock_guard<std::mutex> lock(mutex_);
    machine_.onProgress(m);
  }
  changed_.notify_all();
}

void RemoteSolver::onOperatorCancel() {
  {
    std::lock_guard<std::mutex> lock(mutex_);
    if (!beside_) cancel_action_ = true;
  }
  changed_.notify_all();
}

long long RemoteSolver::resends() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return machine_.resends();
}

void RemoteSolver::wake() {
  // Taking the lock orders the notification after a solve that is about to
  // wait: it cannot be missed between its step and its wait.
  { std::lock_guard<std::mutex> lock(mutex_); }
  changed_.notify_all();
}

}  // namespace grtc::coordinator
