#include "grtc/coordinator/session_record.h"

#include <spdlog/spdlog.h>

#include <algorithm>

#include "grtc/common/errors.h"

namespace grtc::coordinator {

SessionRecord::SessionRecord(std::string session_id, std::string source, double overall_time_s)
    : session_id_(std::move(session_id)),
      source_(std::move(source)),
      overall_time_s_(overall_time_s),
      exit_code_(kExitNoSolution) {}

void SessionRecord::start(Clock::time_point t0, sim::Snapshot start_state) {
  std::lock_guard<std::mutex> lock(mutex_);
  started_ = true;
  t0_ = t0;
  start_state_ = std::move(start_state);
  state_ = SessionState::kGuidance;
}

bool SessionRecord::onProgress(const planner::SessionProgress& p) {
  std::lock_guard<std::mutex> lock(mutex_);
  const bool changed = p.phase != progress_.phase || p.action_index != progress_.action_index;
  progress_ = p;
  if (const std::optional<SessionState> s = parseSessionState(p.phase))
    state_ = *s;
  else
    spdlog::warn("{}: the session reports an unknown phase '{}'", session_id_, p.phase);
  return changed;
}

void SessionRecord::finish(planner::SessionResult result, int exit_code) {
  std::lock_guard<std::mutex> lock(mutex_);
  result_ = std::move(result);
  state_ = result_.success ? SessionState::kSucceeded : SessionState::kFailed;
  exit_code_ = exit_code;
  finished_ = true;
}

bool SessionRecord::started() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return started_;
}
bool SessionRecord::finished() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return finished_;
}
Clock::time_point SessionRecord::startedAt() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return t0_;
}
SessionState SessionRecord::state() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return state_;
}
int SessionRecord::exitCode() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return exit_code_;
}
planner::SessionResult SessionRecord::result() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return result_;
}
sim::Snapshot SessionRecord::startState() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return start_state_;
}

grtc_msgs::session_status_t SessionRecord::status(Clock::time_point now) const {
  std::lock_guard<std::mutex> lock(mutex_);
  grtc_msgs::session_status_t s{};
  s.session_id = session_id_;
  s.state = std::string(stateName(state_));
  s.source = source_;
  const planner::SessionProgress& p = progress_;
  s.action_index = p.action_index;
  s.action = p.action;
  s.phase_elapsed_s = std::max(0.0, p.phase_elapsed_s);
  s.phase_budget_s = std::max(0.0, p.phase_budget_s);
  s.session_elapsed_s = finished_ ? result_.total_time_s : started_ ? secondsBetween(t0_, now) : 0.0;
  s.session_budget_s = overall_time_s_;
  s.proposed_actions = finished_ ? result_.proposed_actions : p.proposed_actions;
  s.successful_actions = finished_ ? result_.successful_actions : p.successful_actions;
  s.guidance_time_s = finished_ ? result_.guidance_time_s : p.guidance_time_s;
  s.failure_reason = finished_ ? result_.failure_reason : "";
  s.num_active = 0;
  return s;
}

}  // namespace grtc::coordinator
