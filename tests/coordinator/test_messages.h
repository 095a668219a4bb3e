// Messages the coordinator's tests play the workers and the state server
// with, and the subproblem the solver tests send.
#pragma once

#include <string>

#include "grtc/planner/subproblem.h"
#include "grtc_msgs/exec_status_t.hpp"
#include "grtc_msgs/plan_progress_t.hpp"
#include "grtc_msgs/plan_result_t.hpp"
#include "grtc_msgs/worker_heartbeat_t.hpp"

namespace grtc::test {

inline grtc_msgs::worker_heartbeat_t heartbeat(const std::string& worker, bool busy = false,
                                               const std::string& request_id = "",
                                               const std::string& session_id = "") {
  grtc_msgs::worker_heartbeat_t m{};
  m.worker_id = worker;
  m.host = "test-host";
  m.pid = 1;
  m.busy = busy;
  m.request_id = request_id;
  m.session_id = session_id;
  return m;
}

/// A reach from a start of `start_size` numbers, seed 7, `budget_s`.
inline planner::Subproblem reachSubproblem(size_t start_size = 12, double budget_s = 5.0) {
  planner::Subproblem sub;
  sub.kind = planner::SubproblemKind::kReach;
  sub.start = sim::Snapshot(start_size, 0.5);
  sub.config.seed = 7;
  sub.config.time_limit_s = budget_s;
  return sub;
}

/// A worker's answer to `request_id`: a one-control plan ending in `final_state`.
inline grtc_msgs::plan_result_t result(const std::string& session_id, const std::string& request_id,
                                       const std::string& worker, bool success, size_t final_size = 12) {
  grtc_msgs::plan_result_t m{};
  m.session_id = session_id;
  m.request_id = request_id;
  m.worker_id = worker;
  m.success = m.exact = m.verified = success;
  m.failure_reason = success ? "" : "timeout";
  m.planning_time_s = 0.5;
  m.closest_goal_distance = -1;
  m.num_controls = 1;
  m.controls = {{0.1, 0.0, 0.0}};
  m.durations_s = {1.0};
  m.final_size = static_cast<int32_t>(final_size);
  m.final_state.assign(final_size, 0.25);
  return m;
}

inline grtc_msgs::exec_status_t execStatus(const std::string& session_id, const std::string& exec_id, int8_t state,
                                           int64_t result_state_id = 0, const std::string& reason = "") {
  grtc_msgs::exec_status_t m{};
  m.session_id = session_id;
  m.exec_id = exec_id;
  m.state = state;
  m.reason = reason;
  m.controls_total = 1;
  m.controls_done = state == grtc_msgs::exec_status_t::STATE_RUNNING ? 0 : 1;
  m.result_state_id = result_state_id;
  return m;
}

}  // namespace grtc::test
