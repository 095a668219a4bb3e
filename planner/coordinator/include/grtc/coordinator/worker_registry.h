// The workers the coordinator knows, from their heartbeats: who is alive,
// who is free, which of our requests each holds, and the push/reach
// alternation (a subproblem prefers the workers the previous one did not
// use). Work a worker still does for another session (a restarted
// coordinator's predecessor) is cancelled once this session has started.
// A cancel may be lost like any datagram: while a worker's heartbeat still
// says it plans a cancelled request (ours, cancelSent(), or another
// session's), the cancel goes again, at most once a second and
// kMaxCancelResends times per request.
//
// Threads: any; one lock of its own, never held while calling out.
#pragma once

#include <cstddef>
#include <map>
#include <mutex>
#include <optional>
#include <set>
#include <string>
#include <vector>

#include "grtc/common/clock.h"
#include "grtc_msgs/plan_cancel_t.hpp"
#include "grtc_msgs/worker_heartbeat_t.hpp"

namespace grtc::coordinator {

struct WorkerInfo {
  Clock::time_point last_seen;  ///< the last heartbeat
  bool busy = false;
  std::string request_id, session_id;  ///< what it says it plans ("" when idle)
  std::string host;
  int pid = 0;
};

/// A request of ours being planned, by the worker's own account.
struct ActiveRequest {
  std::string request_id, worker_id;
};

class WorkerRegistry {
 public:
  /// `worker_timeout_s`: no heartbeat this long and the worker is gone.
  WorkerRegistry(std::string session_id, double worker_timeout_s, bool verbose = true);

  static constexpr int kMaxCancelResends = 5;
  static constexpr double kCancelResendS = 1.0;

  /// Records the heartbeat. Returns the cancel to publish: for a request of
  /// another session the worker is busy with (after sessionStarted()), or a
  /// cancel of ours or theirs again (see above).
  std::optional<grtc_msgs::plan_cancel_t> onHeartbeat(const grtc_msgs::worker_heartbeat_t& m,
                                                      Clock::time_point now);
  /// `c` (one of our requests, to c.worker_id) was published at `now`.
  void cancelSent(const grtc_msgs::plan_cancel_t& c, Clock::time_point now);
  /// Cancels published again so far.
  long long cancelsResent() const;
  /// From now on other sessions' work is cancelled (one coordinator per bus).
  void sessionStarted();

  int alive(Clock::time_point now) const;
  bool isAlive(const std::string& worker_id, Clock::time_point now) const;
  std::optional<WorkerInfo> worker(const std::string& worker_id) const;

  /// Free: alive, idle by its own account, and nothing of ours in flight.
  /// Those the previous subproblem did not use first, then by id.
  std::vector<std::string> freeWorkers(Clock::time_point now) const;
  /// Up to `max` of freeWorkers(), in that order, marked as holding a request
  /// of ours until release().
  std::vector<std::string> claimFree(size_t max, Clock::time_point now);
  void release(const std::string& worker_id);
  /// The workers the last (action) subproblem used: the next one prefers the others.
  void setPreviousSubproblemWorkers(std::vector<std::string> workers);

  /// Our session's requests alive workers report busy with (at most `max`).
  std::vector<ActiveRequest> activeRequests(Clock::time_point now, size_t max) const;

 private:
  bool aliveLocked(const WorkerInfo& w, Clock::time_point now) const;
  std::vector<std::string> freeLocked(Clock::time_point now) const;

  const std::string session_id_;
  const double timeout_s_;
  const bool verbose_;
  mutable std::mutex mutex_;
  std::map<std::string, WorkerInfo> workers_;
  std::set<std::string> assigned_;  ///< workers with one of our requests in flight
  std::vector<std::string> previous_;
  struct Cancelled {
    grtc_msgs::plan_cancel_t cancel;
    Clock::time_point last_sent;
    int resends = 0;
  };
  /// `c` as sent at `now`, remembered (bounded: the oldest are forgotten).
  void rememberCancelLocked(const grtc_msgs::plan_cancel_t& c, Clock::time_point now);
  std::map<std::string, Cancelled> cancelled_;  ///< by request id: ours and other sessions'
  std::vector<std::string> cancel_order_;       ///< request ids, oldest first
  long long cancels_resent_ = 0;
  bool started_ = false;
};

}  // namespace grtc::coordinator
