// The session as GRTC_SESSION_STATUS reports it: its state (waiting, the
// planning core's phases, succeeded / failed), the core's latest progress,
// and once finished its result and exit code.
//
// Threads: any; one lock of its own.
#pragma once

#include <mutex>
#include <string>

#include "grtc/common/clock.h"
#include "grtc/coordinator/enums.h"
#include "grtc/planner/guided_session.h"
#include "grtc_msgs/session_status_t.hpp"

namespace grtc::coordinator {

class SessionRecord {
 public:
  SessionRecord(std::string session_id, std::string source, double overall_time_s);

  /// The session starts at `t0` from `start_state` (state "guidance").
  void start(Clock::time_point t0, sim::Snapshot start_state);
  /// The planning core's progress: true if the phase or the action changed
  /// (worth a status at once).
  bool onProgress(const planner::SessionProgress& p);
  /// The end: state succeeded or failed.
  void finish(planner::SessionResult result, int exit_code);

  bool started() const;
  bool finished() const;
  Clock::time_point startedAt() const;
  SessionState state() const;
  int exitCode() const;
  planner::SessionResult result() const;
  sim::Snapshot startState() const;

  /// The status at `now`: everything but scene_id, log_path and the active
  /// requests (which other parts know).
  grtc_msgs::session_status_t status(Clock::time_point now) const;

 private:
  const std::string session_id_, source_;
  const double overall_time_s_;
  mutable std::mutex mutex_;
  SessionState state_ = SessionState::kWaiting;
  bool started_ = false, finished_ = false;
  Clock::time_point t0_;
  sim::Snapshot start_state_;
  planner::SessionProgress progress_;
  planner::SessionResult result_;
  int exit_code_;
};

}  // namespace grtc::coordinator
