// The final statuses of the last executions, so that whoever executes plans
// (grtc-sim, grtc-bridge) answers a repeated request with the status it
// already sent instead of running the plan again (requests are idempotent).
#pragma once

#include <cstddef>
#include <deque>
#include <string>

#include "grtc_msgs/exec_status_t.hpp"

namespace grtc::msg {

class FinalStatuses {
 public:
  explicit FinalStatuses(size_t capacity) : capacity_(capacity < 1 ? 1 : capacity) {}

  /// Keeps `s`, forgetting the oldest beyond the capacity.
  void remember(const grtc_msgs::exec_status_t& s) {
    statuses_.push_back(s);
    trim();
  }
  /// Replaces everything (a state file's list), oldest first.
  void assign(std::deque<grtc_msgs::exec_status_t> statuses) {
    statuses_ = std::move(statuses);
    trim();
  }
  /// The latest final status of that execution, or null.
  const grtc_msgs::exec_status_t* recall(const std::string& session_id, const std::string& exec_id) const {
    for (auto it = statuses_.rbegin(); it != statuses_.rend(); ++it)
      if (it->session_id == session_id && it->exec_id == exec_id) return &*it;
    return nullptr;
  }
  /// Oldest first.
  const std::deque<grtc_msgs::exec_status_t>& all() const { return statuses_; }

 private:
  void trim() {
    while (statuses_.size() > capacity_) statuses_.pop_front();
  }
  size_t capacity_;
  std::deque<grtc_msgs::exec_status_t> statuses_;
};

}  // namespace grtc::msg
