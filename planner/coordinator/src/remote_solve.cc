#include "grtc/coordinator/remote_solve.h"

#include <fmt/format.h>
#include <spdlog/spdlog.h>

#include <algorithm>

#include "grtc/messaging/channels.h"
#include "grtc/messaging/convert.h"

namespace grtc::coordinator {

namespace ch = msg::channel;

namespace {
constexpr double kMinBudgetS = 0.05;  ///< less than this left: no new attempt
}  // namespace

RemoteSolve::RemoteSolve(WorkerRegistry& workers, SolveSettings settings, std::atomic<int>& request_counter)
    : workers_(workers), settings_(std::move(settings)), request_counter_(request_counter) {}

void RemoteSolve::start(const planner::Subproblem& sub, std::string scene_id, int64_t start_state_id,
                        Clock::time_point now) {
  active_ = true;
  sub_ = sub;
  scene_id_ = std::move(scene_id);
  start_state_id_ = start_state_id;
  t0_ = now;
  // Seeds: the first attempt uses the subproblem's own seed, so one worker
  // finds exactly the plan the in-process session would.
  seeds_.clear();
  const int race = settings_.beside ? 1 : settings_.race;  // beside the actions: one worker, the others plan them
  for (int k = 0; k < race; ++k) seeds_.push_back(sub.config.seed + static_cast<unsigned>(k) * 1000003u);
  attempts_.clear();
  used_.clear();
  last_failure_.clear();
  results_.clear();
  progress_.clear();
}

void RemoteSolve::onResult(const grtc_msgs::plan_result_t& m) {
  if (!active_ || m.session_id != settings_.session_id) return;
  results_.emplace(m.request_id, m);  // the first copy wins; re-sends are the same
}

void RemoteSolve::onProgress(const grtc_msgs::plan_progress_t& m) {
  if (!active_ || m.session_id != settings_.session_id) return;
  progress_[m.request_id] = m;
}

std::vector<std::string> RemoteSolve::requestIds() const {
  std::vector<std::string> out;
  for (const Attempt& a : attempts_) out.push_back(a.request.request_id);
  return out;
}

SolveStep RemoteSolve::step(Clock::time_point now) {
  SolveStep out;
  if (!active_) return out;
  // Beside the actions only while another worker is left for them.
  if (settings_.beside && workers_.alive(now) < 2) {
    finish(out, "no_spare_worker", now);
    return out;
  }
  const double budget = sub_.config.time_limit_s;
  if (secondsBetween(t0_, now) > budget + settings_.grace_s) {
    finish(out, last_failure_.empty() ? "timeout" : last_failure_, now);
    return out;
  }
  if (takeResults(out, now)) return out;
  watchWorkers(out, now);
  dispatch(out, now);

  const double left = budget - secondsBetween(t0_, now);
  const bool pending = std::any_of(attempts_.begin(), attempts_.end(), [](const Attempt& a) { return !a.done; });
  if (!pending && seeds_.empty()) {
    finish(out, last_failure_.empty() ? "timeout" : last_failure_, now);
    return out;
  }
  if (!pending && left <= kMinBudgetS) {
    finish(out, attempts_.empty() ? "no_worker" : "timeout", now);
    return out;
  }

  // Progress of the attempt furthest along, for the session's display.
  for (const Attempt& a : attempts_)
    if (!a.done)
      if (const auto p = progress_.find(a.request.request_id); p != progress_.end()) {
        out.progress =
            planner::PlanningProgress{secondsBetween(t0_, now), budget, p->second.propagations, p->second.tree_motions};
        break;
      }
  return out;
}

SolveStep RemoteSolve::abort(const std::string& why, Clock::time_point now) {
  SolveStep out;
  if (active_) finish(out, why, now);
  return out;
}

bool RemoteSolve::takeResults(SolveStep& out, Clock::time_point now) {
  for (Attempt& a : attempts_) {
    if (a.done) continue;
    const auto it = results_.find(a.request.request_id);
    if (it == results_.end()) continue;
    a.done = true;
    workers_.release(a.worker);
    const grtc_msgs::plan_result_t& r = it->second;
    note(fmt::format("{} <- {}: {} in {:.2f} s ({} controls{})", a.request.request_id, a.worker,
                     r.success ? "plan" : "no plan: " + r.failure_reason, r.planning_time_s, r.num_controls,
                     r.direct ? ", straight path" : ""));
    if (!r.success) {
      last_failure_ = r.failure_reason;
      continue;
    }
    if (r.final_state.size() != sub_.start.size()) {
      last_failure_ = "bad_result:final_state_size";
      continue;
    }
    SolveOutcome o;
    o.success = true;
    o.result = r;
    o.planning_time_s = secondsBetween(t0_, now);
    if (!settings_.beside) workers_.setPreviousSubproblemWorkers(used_);
    for (Attempt& other : attempts_)
      if (!other.done) cancel(out, other, "race won by " + a.worker, now);
    out.outcome = std::move(o);
    active_ = false;
    return true;
  }
  return false;
}

void RemoteSolve::watchWorkers(SolveStep& out, Clock::time_point now) {
  for (Attempt& a : attempts_) {
    if (a.done) continue;
    const std::optional<WorkerInfo> w = workers_.worker(a.worker);
    if (w && workers_.isAlive(a.worker, now)) {
      // A request the worker never saw, or whose result never came back
      // (lost datagrams): send it again.
      const bool acknowledged = w->request_id == a.request.request_id;
      if (acknowledged) a.acknowledged = true;
      const double wait = a.acknowledged ? std::min(kLostResultResendS, settings_.resend_after_s) : settings_.resend_after_s;
      if (!acknowledged && secondsBetween(a.last_sent, now) > wait && w->last_seen > a.last_sent) {
        a.last_sent = now;
        ++resends_;
        note(fmt::format("{} -> {}: {}, sent again", a.request.request_id, a.worker,
                         a.acknowledged ? "idle without its result arriving" : "not acknowledged"));
        publishRequest(out, a.request);
      }
      continue;
    }
    // Gone silent: its seed goes back to the queue.
    a.done = true;
    workers_.release(a.worker);
    seeds_.push_front(static_cast<unsigned>(a.request.seed));
    note(fmt::format("{}: worker {} stopped answering; giving the request to another worker", a.request.request_id,
                     a.worker));
  }
}

void RemoteSolve::dispatch(SolveStep& out, Clock::time_point now) {
  // Queued seeds to free workers, with what is left of the budget.
  const double left = sub_.config.time_limit_s - secondsBetween(t0_, now);
  if (seeds_.empty() || left <= kMinBudgetS) return;
  for (const std::string& worker : workers_.claimFree(seeds_.size(), now)) {
    Attempt a;
    a.worker = worker;
    planner::Subproblem attempt = sub_;
    attempt.config.seed = seeds_.front();
    attempt.config.time_limit_s = left;
    seeds_.pop_front();
    const std::string id = fmt::format("{}/a{}/{}/{}", settings_.session_id, sub_.action_index,
                                       planner::subproblemName(sub_.kind), ++request_counter_);
    a.request = msg::requestFor(attempt, settings_.session_id, id, worker, scene_id_, start_state_id_);
    a.last_sent = now;
    used_.push_back(worker);
    note(fmt::format("{} -> {} ({} seed {}, {:.1f} s{})", id, worker, planner::plannerName(attempt.config.planner),
                     attempt.config.seed, left, settings_.beside ? ", beside the actions" : ""));
    publishRequest(out, a.request);
    attempts_.push_back(std::move(a));
  }
}

// A subproblem with margins (plans a robot executes) travels as a
// margined_plan_request_t; every other as the plain request.
void RemoteSolve::publishRequest(SolveStep& out, const grtc_msgs::plan_request_t& request) const {
  const planner::ExecutionMargins margins = planner::marginsOf(sub_);
  if (!margins.any())
    out.publish.push_back({ch::kPlanRequest, request});
  else
    out.publish.push_back({ch::kPlanRequestMargined, msg::marginedRequestFor(request, margins)});
}

void RemoteSolve::cancel(SolveStep& out, Attempt& a, const std::string& why, Clock::time_point now) {
  a.done = true;
  workers_.release(a.worker);
  grtc_msgs::plan_cancel_t c{};
  c.session_id = settings_.session_id;
  c.request_id = a.request.request_id;
  c.worker_id = a.worker;
  c.reason = why;
  workers_.cancelSent(c, now);
  out.publish.push_back({ch::kPlanCancel, c});
}

void RemoteSolve::finish(SolveStep& out, const std::string& why, Clock::time_point now) {
  for (Attempt& a : attempts_)
    if (!a.done) cancel(out, a, why, now);
  SolveOutcome o;
  o.failure_reason = why;
  o.planning_time_s = secondsBetween(t0_, now);
  out.outcome = std::move(o);
  active_ = false;
}

void RemoteSolve::note(const std::string& line) const {
  if (settings_.verbose) spdlog::info("{}", line);
}

}  // namespace grtc::coordinator
