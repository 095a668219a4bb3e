#include "grtc/coordinator/worker_registry.h"

#include <fmt/format.h>
#include <spdlog/spdlog.h>

#include <algorithm>

namespace grtc::coordinator {

WorkerRegistry::WorkerRegistry(std::string session_id, double worker_timeout_s, bool verbose)
    : session_id_(std::move(session_id)), timeout_s_(worker_timeout_s), verbose_(verbose) {}

bool WorkerRegistry::aliveLocked(const WorkerInfo& w, Clock::time_point now) const {
  return secondsBetween(w.last_seen, now) < timeout_s_;
}

std::optional<grtc_msgs::plan_cancel_t> WorkerRegistry::onHeartbeat(const grtc_msgs::worker_heartbeat_t& m,
                                                                     Clock::time_point now) {
  std::lock_guard<std::mutex> lock(mutex_);
  const auto known = workers_.find(m.worker_id);
  const bool is_new = known == workers_.end() || !aliveLocked(known->second, now);
  WorkerInfo& w = workers_[m.worker_id];
  w.last_seen = now;
  w.busy = m.busy;
  w.request_id = m.request_id;
  w.session_id = m.session_id;
  w.host = m.host;
  w.pid = m.pid;
  if (is_new && verbose_) spdlog::info("worker {} (host {}, pid {}) is up", m.worker_id, m.host, m.pid);
  if (!m.busy) return std::nullopt;
  if (const auto it = cancelled_.find(m.request_id); it != cancelled_.end()) {
    // Cancelled, yet still planned by its own account: the cancel was lost.
    Cancelled& c = it->second;
    if (c.cancel.worker_id != m.worker_id || c.resends >= kMaxCancelResends ||
        secondsBetween(c.last_sent, now) < kCancelResendS)
      return std::nullopt;
    c.last_sent = now;
    ++c.resends;
    ++cancels_resent_;
    if (verbose_) spdlog::info("cancel of {} sent to {} again (#{})", m.request_id, m.worker_id, c.resends);
    return c.cancel;
  }
  // One coordinator per bus: work left over from an earlier session (a
  // restarted coordinator) is cancelled so the worker is free again.
  if (!started_ || m.session_id == session_id_) return std::nullopt;
  if (verbose_)
    spdlog::info("cancelling {} on {}: left over from session {}", m.request_id, m.worker_id, m.session_id);
  grtc_msgs::plan_cancel_t c{};
  c.session_id = session_id_;
  c.request_id = m.request_id;
  c.worker_id = m.worker_id;
  c.reason = "superseded by session " + session_id_;
  rememberCancelLocked(c, now);
  return c;
}

void WorkerRegistry::cancelSent(const grtc_msgs::plan_cancel_t& c, Clock::time_point now) {
  std::lock_guard<std::mutex> lock(mutex_);
  rememberCancelLocked(c, now);
}

void WorkerRegistry::rememberCancelLocked(const grtc_msgs::plan_cancel_t& c, Clock::time_point now) {
  constexpr size_t kMaxRemembered = 256;
  if (cancelled_.emplace(c.request_id, Cancelled{c, now, 0}).second) cancel_order_.push_back(c.request_id);
  while (cancel_order_.size() > kMaxRemembered) {
    cancelled_.erase(cancel_order_.front());
    cancel_order_.erase(cancel_order_.begin());
  }
}

long long WorkerRegistry::cancelsResent() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return cancels_resent_;
}

void WorkerRegistry::sessionStarted() {
  std::lock_guard<std::mutex> lock(mutex_);
  started_ = true;
}

int WorkerRegistry::alive(Clock::time_point now) const {
  std::lock_guard<std::mutex> lock(mutex_);
  int n = 0;
  for (const auto& [id, w] : workers_) n += aliveLocked(w, now) ? 1 : 0;
  return n;
}

bool WorkerRegistry::isAlive(const std::string& worker_id, Clock::time_point now) const {
  std::lock_guard<std::mutex> lock(mutex_);
  const auto it = workers_.find(worker_id);
  return it != workers_.end() && aliveLocked(it->second, now);
}

std::optional<WorkerInfo> WorkerRegistry::worker(const std::string& worker_id) const {
  std::lock_guard<std::mutex> lock(mutex_);
  const auto it = workers_.find(worker_id);
  if (it == workers_.end()) return std::nullopt;
  return it->second;
}

std::vector<std::string> WorkerRegistry::freeLocked(Clock::time_point now) const {
  std::vector<std::string> out;
  for (const auto& [id, w] : workers_)
    if (aliveLocked(w, now) && !w.busy && !assigned_.count(id)) out.push_back(id);
  std::stable_partition(out.begin(), out.end(), [&](const std::string& id) {
    return std::find(previous_.begin(), previous_.end(), id) == previous_.end();
  });
  return out;
}

std::vector<std::string> WorkerRegistry::freeWorkers(Clock::time_point now) const {
  std::lock_guard<std::mutex> lock(mutex_);
  return freeLocked(now);
}

std::vector<std::string> WorkerRegistry::claimFree(size_t max, Clock::time_point now) {
  std::lock_guard<std::mutex> lock(mutex_);
  std::vector<std::string> out = freeLocked(now);
  if (out.size() > max) out.resize(max);
  assigned_.insert(out.begin(), out.end());
  return out;
}

void WorkerRegistry::release(const std::string& worker_id) {
  std::lock_guard<std::mutex> lock(mutex_);
  assigned_.erase(worker_id);
}

void WorkerRegistry::setPreviousSubproblemWorkers(std::vector<std::string> workers) {
  std::lock_guard<std::mutex> lock(mutex_);
  previous_ = std::move(workers);
}

std::vector<ActiveRequest> WorkerRegistry::activeRequests(Clock::time_point now, size_t max) const {
  std::lock_guard<std::mutex> lock(mutex_);
  std::vector<ActiveRequest> out;
  for (const auto& [id, w] : workers_)
    if (aliveLocked(w, now) && w.busy && w.session_id == session_id_ && out.size() < max)
      out.push_back({w.request_id, id});
  return out;
}

}  // namespace grtc::coordinator
