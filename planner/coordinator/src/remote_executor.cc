#include "grtc/coordinator/remote_executor.h"

#include <fmt/format.h>
#include <spdlog/spdlog.h>

#include <algorithm>
#include <chrono>
#include <cmath>

#include "grtc/messaging/channels.h"
#include "grtc/messaging/convert.h"

namespace grtc::coordinator {

namespace ch = msg::channel;
using grtc_msgs::exec_status_t;

namespace {
constexpr auto kPoll = std::chrono::milliseconds(100);  ///< a step at least this often
}  // namespace

double executionTimeout(double duration_s) { return 30.0 + 2.0 * duration_s; }

RemoteExecution::RemoteExecution(grtc_msgs::exec_request_t request, sim::Snapshot predicted, double timeout_s,
                                 double resend_after_s, Clock::time_point now, bool verbose)
    : request_(std::move(request)),
      predicted_(std::move(predicted)),
      timeout_s_(timeout_s),
      resend_after_s_(resend_after_s),
      sent_(now),
      last_sent_(now),
      verbose_(verbose) {}

void RemoteExecution::onStatus(const exec_status_t& m, Clock::time_point now) {
  if (m.session_id != request_.session_id || m.exec_id != request_.exec_id) return;
  last_heard_ = now;
  const bool final_known = status_ && status_->state != exec_status_t::STATE_RUNNING;
  if (final_known && m.state == exec_status_t::STATE_RUNNING) return;  // a late copy: the end is known
  status_ = m;
}

double RemoteExecution::runningSilenceS() const { return std::max(2.0 * resend_after_s_, 1.5); }

ExecStep RemoteExecution::step(Clock::time_point now, const std::optional<WorldAt>& world) {
  ExecStep out;
  const bool late = secondsBetween(sent_, now) > timeout_s_;
  const bool over = status_ && status_->state != exec_status_t::STATE_RUNNING &&
                    status_->state != exec_status_t::STATE_REFUSED;
  if (over) {
    // Done or failed: the outcome is the state it left the world in.
    if (!(world && world->state_id >= status_->result_state_id)) {
      if (late) out.outcome = planner::ExecutionOutcome{false, "no_state_after_execution", {}};
      return out;
    }
    planner::ExecutionOutcome o;
    o.ok = status_->state == exec_status_t::STATE_DONE;
    o.reason = status_->reason;
    o.state = world->snapshot;
    const std::string& id = request_.exec_id;
    if (o.ok && o.state != predicted_ && verbose_) {
      double worst = 0;
      for (size_t i = 0; i < o.state.size() && i < predicted_.size(); ++i)
        worst = std::max(worst, std::fabs(o.state[i] - predicted_[i]));
      spdlog::info("{}: executed state differs from the prediction (max |diff| {:.3g})", id, worst);
    }
    if (verbose_) spdlog::info("{}: {} -> state {}", id, o.ok ? "done" : "failed: " + o.reason, world->state_id);
    out.outcome = std::move(o);
    return out;
  }
  if (late) {
    out.outcome = planner::ExecutionOutcome{false, "timeout", {}};
  } else if (!status_ || status_->state == exec_status_t::STATE_RUNNING) {
    // No answer: the request was lost. Running but silent, or the world
    // past the state the status reported for a while (the state server
    // publishes the new state just before the final status): its end was lost.
    const char* why = "no answer";
    bool due = false;
    if (!status_) {
      due = secondsBetween(last_sent_, now) > resend_after_s_;
    } else {
      const double quiet = secondsBetween(std::max(last_sent_, *last_heard_), now);
      const bool ahead = world && world->state_id > status_->result_state_id;
      if (!ahead) ahead_since_.reset();
      else if (!ahead_since_) ahead_since_ = now;
      const bool moved_on = ahead_since_ && secondsBetween(*ahead_since_, now) > kAheadGraceS && quiet > kAheadGraceS &&
                            secondsBetween(last_sent_, now) > resend_after_s_;
      due = quiet > runningSilenceS() || moved_on;
      why = moved_on ? "the world moved on without its end" : "the executor has been silent";
    }
    if (due) {
      last_sent_ = now;
      ++resends_;
      if (verbose_) spdlog::info("{}: {}: exec request sent again (#{})", request_.exec_id, why, resends_);
      out.resend = request_;  // idempotent by exec_id: the executor answers with its status
    }
  } else if (status_->state == exec_status_t::STATE_REFUSED) {
    out.outcome = planner::ExecutionOutcome{false, "refused:" + status_->reason, {}};
  }
  return out;
}

RemoteExecutor::RemoteExecutor(msg::Bus& bus, const Clock& clock, const SystemView& system, PlanVerifier& verifier,
                               ExecutorSettings settings, const std::atomic<bool>& stop)
    : bus_(bus), clock_(clock), system_(system), verifier_(verifier), settings_(std::move(settings)), stop_(stop) {}

planner::ExecutionOutcome RemoteExecutor::execute(const sim::Snapshot& start, const planner::Plan& plan,
                                                  const sim::Snapshot& predicted, const std::string& label) {
  if (const std::string bad = verifier_.waitAll(); !bad.empty()) return {false, "coordinator_verify:" + bad, {}};
  if (pending_) {
    const planner::ExecutionOutcome previous = waitForPending();
    if (!previous.ok) return {false, "previous_execution:" + previous.reason, previous.state};
    if (previous.state != start)  // this plan was planned from a state the world is not in
      return {false, "previous_execution:deviated", previous.state};
  }
  const std::optional<WorldAt> world = system_.world();
  if (!world) return {false, "no_world_state", {}};
  if (world->snapshot != start) {
    // Planned from a state the server is not in (a late or reordered world
    // state): nothing runs from it.
    spdlog::warn("{}: not executing '{}': planned from a state that is not the server's state {}",
                 settings_.session_id, label, world->state_id);
    return {false, "stale_start", world->snapshot};
  }
  grtc_msgs::exec_request_t request{};
  request.session_id = settings_.session_id;
  request.label = label;
  request.start_state_id = world->state_id;
  msg::putPlan(plan, request);
  {
    std::lock_guard<std::mutex> lock(mutex_);  // a status arriving at once finds it pending
    request.exec_id = fmt::format("{}/e{}", settings_.session_id, ++exec_counter_);
    if (settings_.verbose)
      spdlog::info("{}: executing '{}' ({} controls, {:.1f} s) from state {}", request.exec_id, label,
                   plan.controls.size(), plan.totalDuration(), request.start_state_id);
    pending_.emplace(request, predicted, executionTimeout(plan.totalDuration()), settings_.resend_after_s,
                     clock_.now(), settings_.verbose);
    bus_.publish(ch::kExecRequest, request);
  }
  if (!settings_.pipeline) return settle();
  return {true, "", predicted};
}

planner::ExecutionOutcome RemoteExecutor::settle() {
  if (!pending_) return {true, "", {}};
  return waitForPending();
}

planner::ExecutionOutcome RemoteExecutor::waitForPending() {
  std::unique_lock<std::mutex> lock(mutex_);
  for (;;) {
    std::optional<planner::ExecutionOutcome> outcome;
    if (stop_) {
      outcome = planner::ExecutionOutcome{false, "cancelled", {}};
    } else {
      ExecStep step = pending_->step(clock_.now(), system_.world());
      if (step.resend) bus_.publish(ch::kExecRequest, *step.resend);
      outcome = std::move(step.outcome);
    }
    if (outcome) {
      resends_ += pending_->resends();
      pending_.reset();
      return *outcome;
    }
    changed_.wait_for(lock, kPoll);
  }
}

void RemoteExecutor::onStatus(const exec_status_t& m) {
  {
    std::lock_guard<std::mutex> lock(mutex_);
    if (pending_) pending_->onStatus(m, clock_.now());
  }
  changed_.notify_all();
}

long long RemoteExecutor::resends() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return resends_ + (pending_ ? pending_->resends() : 0);
}

void RemoteExecutor::wake() {
  { std::lock_guard<std::mutex> lock(mutex_); }
  changed_.notify_all();
}

}  // namespace grtc::coordinator
