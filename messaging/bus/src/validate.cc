#include "grtc/messaging/validate.h"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <vector>

#include "grtc/common/problem_limits.h"

namespace grtc::msg {
namespace {

using L = MessageLimits;

// Collects the first problem; later checks are skipped once one is found.
class Check {
 public:
  /// Free text of at most `max` bytes.
  Check& text(const std::string& s, const char* field, size_t max = L::kMaxId) {
    if (ok() && s.size() > max) why_ = fmt::format("{}: {} bytes, at most {}", field, s.size(), max);
    if (ok()) {
      if (const std::string why = textProblem(s); !why.empty()) why_ = fmt::format("{}: {}", field, why);
    }
    return *this;
  }
  /// An identifier, possibly empty.
  Check& id(const std::string& s, const char* field) {
    if (ok() && !s.empty()) {
      if (const std::string why = idProblem(s); !why.empty()) why_ = fmt::format("{}: {}", field, why);
    }
    return *this;
  }
  /// A required identifier.
  Check& nonEmpty(const std::string& s, const char* field) {
    if (ok() && s.empty()) why_ = fmt::format("{}: empty", field);
    return id(s, field);
  }
  Check& finite(double v, const char* field, double max = L::kMaxMagnitude) {
    if (ok() && !(std::isfinite(v) && std::fabs(v) <= max)) why_ = fmt::format("{}: {} is not a finite number within +-{}", field, v, max);
    return *this;
  }
  Check& nonNegative(double v, const char* field, double max = L::kMaxSeconds) {
    finite(v, field, max);
    if (ok() && v < 0) why_ = fmt::format("{}: {} is negative", field, v);
    return *this;
  }
  Check& count(long long n, long long max, const char* field) {
    if (ok() && (n < 0 || n > max)) why_ = fmt::format("{}: {} not in 0..{}", field, n, max);
    return *this;
  }
  Check& finiteAll(const std::vector<double>& v, const char* field, double max) {
    for (double x : v)
      if (ok() && !(std::isfinite(x) && std::fabs(x) <= max)) why_ = fmt::format("{}: {} is not a finite number within +-{}", field, x, max);
    return *this;
  }
  template <class Rows>
  Check& finiteRows(const Rows& rows, const char* field, double max) {
    for (const auto& row : rows)
      for (double x : row)
        if (ok() && !(std::isfinite(x) && std::fabs(x) <= max)) why_ = fmt::format("{}: {} is not a finite number within +-{}", field, x, max);
    return *this;
  }
  Check& oneOf(int v, std::initializer_list<int> allowed, const char* field) {
    bool found = false;
    for (int a : allowed) found = found || a == v;
    if (ok() && !found) why_ = fmt::format("{}: unknown value {}", field, v);
    return *this;
  }
  Check& header(const grtc_msgs::header_t& h) {
    if (ok()) why_ = problemIn(h);
    return *this;
  }
  bool ok() const { return why_.empty(); }
  std::string why() const { return why_; }

 private:
  std::string why_;
};

// Snapshots hold MuJoCo state (warm starts can be large accelerations).
constexpr double kSnapshotMax = 1e12;

// Length of the UTF-8 sequence starting at s[i] and its code point; 0 if it
// is not one (overlong forms, surrogates and stray bytes included).
size_t utf8At(std::string_view s, size_t i, uint32_t& cp) {
  const auto b = [&](size_t k) { return static_cast<unsigned char>(s[k]); };
  const unsigned char c = b(i);
  size_t n = c < 0x80 ? 1 : (c & 0xe0) == 0xc0 ? 2 : (c & 0xf0) == 0xe0 ? 3 : (c & 0xf8) == 0xf0 ? 4 : 0;
  if (n == 0 || i + n > s.size()) return 0;
  cp = n == 1 ? c : n == 2 ? c & 0x1f : n == 3 ? c & 0x0f : c & 0x07;
  for (size_t k = 1; k < n; ++k) {
    if ((b(i + k) & 0xc0) != 0x80) return 0;
    cp = (cp << 6) | (b(i + k) & 0x3f);
  }
  static constexpr uint32_t kMin[5] = {0, 0, 0x80, 0x800, 0x10000};
  if (cp < kMin[n] || cp > 0x10ffff || (cp >= 0xd800 && cp <= 0xdfff)) return 0;
  return n;
}

bool isControl(uint32_t cp) { return cp < 0x20 || (cp >= 0x7f && cp < 0xa0); }

}  // namespace

std::string idProblem(std::string_view s) {
  if (s.size() > L::kMaxId) return fmt::format("{} bytes, at most {}", s.size(), L::kMaxId);
  for (size_t i = 0; i < s.size(); ++i) {
    const auto c = static_cast<unsigned char>(s[i]);
    if (c < 0x21 || c > 0x7e) return fmt::format("byte {} (0x{:02x}) is not printable ASCII", i, c);
  }
  return "";
}

std::string textProblem(std::string_view s) {
  for (size_t i = 0; i < s.size();) {
    uint32_t cp = 0;
    const size_t n = utf8At(s, i, cp);
    if (n == 0) return fmt::format("byte {} (0x{:02x}) is not UTF-8", i, static_cast<unsigned char>(s[i]));
    if (isControl(cp) && cp != '\t' && cp != '\n') return fmt::format("control character U+{:04X} at byte {}", cp, i);
    i += n;
  }
  return "";
}

std::string printable(std::string_view s) {
  std::string out;
  out.reserve(s.size());
  for (size_t i = 0; i < s.size();) {
    uint32_t cp = 0;
    const size_t n = utf8At(s, i, cp);
    if (n == 0 || isControl(cp)) {
      for (size_t k = 0; k < std::max<size_t>(n, 1); ++k)
        out += fmt::format("\\x{:02x}", static_cast<unsigned char>(s[i + k]));
      i += std::max<size_t>(n, 1);
    } else {
      out.append(s.substr(i, n));
      i += n;
    }
  }
  return out;
}

std::string sanitizedText(std::string_view s, size_t max) {
  std::string out;
  for (size_t i = 0; i < s.size();) {
    uint32_t cp = 0;
    const size_t n = utf8At(s, i, cp);
    if (n == 0 || (isControl(cp) && cp != '\t' && cp != '\n')) {
      if (out.size() + 1 > max) break;
      out += ' ';
      i += std::max<size_t>(n, 1);
      continue;
    }
    if (out.size() + n > max) break;
    out.append(s.substr(i, n));
    i += n;
  }
  return out;
}

std::string problemIn(const grtc_msgs::header_t& m) {
  Check c;
  c.nonEmpty(m.sender_id, "header.sender_id");
  if (c.ok() && m.seq < 1) return fmt::format("header.seq: {} is not positive", m.seq);
  if (c.ok() && m.utime <= 0) return fmt::format("header.utime: {} is not positive", m.utime);
  return c.why();
}

std::string problemIn(const grtc_msgs::scene_t& m) {
  Check c;
  c.header(m.header).nonEmpty(m.scene_id, "scene_id").text(m.name, "name", L::kMaxText);
  if (c.ok() && m.mjcf.empty()) return "mjcf: empty";
  c.text(m.mjcf, "mjcf", L::kMaxMjcf);  // newlines and tabs are text; a \r is not
  return c.why();
}

std::string problemIn(const grtc_msgs::world_state_t& m) {
  Check c;
  c.header(m.header).nonEmpty(m.scene_id, "scene_id").count(m.state_id, 1LL << 50, "state_id");
  c.nonNegative(m.sim_time_s, "sim_time_s").id(m.source, "source");
  c.count(m.snapshot_size, L::kMaxSnapshot, "snapshot_size").finiteAll(m.snapshot, "snapshot", kSnapshotMax);
  for (double v : m.robot_pose) c.finite(v, "robot_pose");
  for (double v : m.gripper_pose) c.finite(v, "gripper_pose");
  c.count(m.num_objects, L::kMaxObjects, "num_objects").finiteRows(m.object_poses, "object_poses", L::kMaxMagnitude);
  for (const auto& n : m.object_names) c.nonEmpty(n, "object_names");
  c.id(m.goal_object, "goal_object").id(m.violation, "violation");
  return c.why();
}

std::string problemIn(const grtc_msgs::action_t& m) {
  Check c;
  c.header(m.header).id(m.session_id, "session_id").count(m.action_id, 1LL << 50, "action_id");
  c.oneOf(m.kind, {grtc_msgs::action_t::KIND_PUSH, grtc_msgs::action_t::KIND_REACH}, "kind");
  if (m.kind == grtc_msgs::action_t::KIND_PUSH) c.nonEmpty(m.object, "object");
  c.id(m.object, "object").finite(m.target_x, "target_x").finite(m.target_y, "target_y");
  c.finite(m.target_radius, "target_radius");
  // A push carries its disc (the console's keys choose it); a reach has none.
  if (c.ok() && m.kind == grtc_msgs::action_t::KIND_PUSH &&
      !(m.target_radius >= kMinTargetRadiusM && m.target_radius <= kMaxTargetRadiusM))
    return fmt::format("target_radius: {} m not in {}..{} m", m.target_radius, kMinTargetRadiusM, kMaxTargetRadiusM);
  if (c.ok() && m.kind == grtc_msgs::action_t::KIND_REACH && m.target_radius != 0)
    return fmt::format("target_radius: {} m, a reach has none (0)", m.target_radius);
  c.nonNegative(m.guidance_s, "guidance_s").text(m.reason, "reason", L::kMaxText);
  return c.why();
}

std::string problemIn(const grtc_msgs::action_outcome_t& m) {
  Check c;
  c.header(m.header).nonEmpty(m.session_id, "session_id").count(m.action_index, 100000, "action_index");
  c.text(m.action, "action", L::kMaxText).id(m.object, "object").finite(m.target_x, "target_x");
  c.finite(m.target_y, "target_y").text(m.failed_phase, "failed_phase").text(m.reason, "reason", L::kMaxText);
  return c.why();
}

std::string problemIn(const grtc_msgs::plan_request_t& m) {
  using R = grtc_msgs::plan_request_t;
  Check c;
  c.header(m.header).nonEmpty(m.session_id, "session_id").nonEmpty(m.request_id, "request_id");
  c.nonEmpty(m.worker_id, "worker_id");
  c.oneOf(m.kind, {R::KIND_APPROACH, R::KIND_PUSH, R::KIND_REACH}, "kind");
  c.count(m.action_index, 100000, "action_index").id(m.object, "object");
  if (m.kind != R::KIND_REACH) c.nonEmpty(m.object, "object");
  c.finite(m.target_x, "target_x").finite(m.target_y, "target_y").nonNegative(m.target_radius, "target_radius", 10);
  c.nonEmpty(m.scene_id, "scene_id").count(m.start_state_id, 1LL << 50, "start_state_id");
  c.count(m.start_size, L::kMaxSnapshot, "start_size").finiteAll(m.start, "start", kSnapshotMax);
  if (c.ok() && m.start_size == 0) return "start_size: 0, a start state is required";
  c.oneOf(m.planner, {R::PLANNER_RRT, R::PLANNER_KPIECE}, "planner");
  c.count(m.seed, 0xffffffffLL, "seed");
  c.nonNegative(m.time_limit_s, "time_limit_s").nonNegative(m.control_duration_s, "control_duration_s", 100);
  c.nonNegative(m.max_linear_mps, "max_linear_mps", 10).nonNegative(m.max_angular_rps, "max_angular_rps", 10);
  c.nonNegative(m.goal_bias, "goal_bias", 1);
  if (c.ok() && (m.time_limit_s <= 0 || m.control_duration_s <= 0 || m.max_linear_mps <= 0 || m.max_angular_rps <= 0))
    return "time_limit_s, control_duration_s and the twist bounds must be positive";
  return c.why();
}

std::string problemIn(const grtc_msgs::margined_plan_request_t& m) {
  Check c;
  c.header(m.header);
  if (!c.ok()) return c.why();
  grtc_msgs::plan_request_t request = m.request;
  request.header = m.header;
  if (std::string why = problemIn(request); !why.empty()) return "request." + why;
  // The scene decides how much grasp margin fits (planner::goalFor); these
  // bounds only keep the numbers sane.
  c.nonNegative(m.shelf_clearance_m, "shelf_clearance_m", kMaxShelfClearanceM);
  c.nonNegative(m.grasp_depth_margin_m, "grasp_depth_margin_m", 0.05);
  c.nonNegative(m.grasp_lateral_margin_m, "grasp_lateral_margin_m", 0.05);
  return c.why();
}

std::string problemIn(const grtc_msgs::plan_progress_t& m) {
  Check c;
  c.header(m.header).nonEmpty(m.request_id, "request_id").nonEmpty(m.worker_id, "worker_id").id(m.session_id, "session_id");
  c.nonNegative(m.elapsed_s, "elapsed_s").nonNegative(m.budget_s, "budget_s");
  c.count(m.propagations, 1LL << 50, "propagations").count(m.tree_motions, 1LL << 50, "tree_motions");
  return c.why();
}

std::string problemIn(const grtc_msgs::plan_result_t& m) {
  Check c;
  c.header(m.header).nonEmpty(m.request_id, "request_id").nonEmpty(m.worker_id, "worker_id").id(m.session_id, "session_id");
  c.text(m.failure_reason, "failure_reason", L::kMaxText).nonNegative(m.planning_time_s, "planning_time_s");
  c.count(m.seed, 0xffffffffLL, "seed").count(m.propagations, 1LL << 50, "propagations");
  c.count(m.valid_propagations, 1LL << 50, "valid_propagations").count(m.physics_steps, 1LL << 55, "physics_steps");
  c.count(m.tree_vertices, 1LL << 31, "tree_vertices").finite(m.closest_goal_distance, "closest_goal_distance", 1e6);
  c.count(m.num_controls, L::kMaxControls, "num_controls").finiteRows(m.controls, "controls", 10);
  c.finiteAll(m.durations_s, "durations_s", 1000);
  for (double d : m.durations_s)
    if (c.ok() && d <= 0) return fmt::format("durations_s: {} is not positive", d);
  c.count(m.final_size, L::kMaxSnapshot, "final_size").finiteAll(m.final_state, "final_state", kSnapshotMax);
  if (c.ok() && m.success && (m.num_controls == 0 || m.final_size == 0))
    return "success without a plan or a final state";
  return c.why();
}

std::string problemIn(const grtc_msgs::plan_cancel_t& m) {
  Check c;
  c.header(m.header).nonEmpty(m.request_id, "request_id").id(m.worker_id, "worker_id");
  c.id(m.session_id, "session_id").text(m.reason, "reason", L::kMaxText);
  return c.why();
}

std::string problemIn(const grtc_msgs::worker_heartbeat_t& m) {
  Check c;
  c.header(m.header).nonEmpty(m.worker_id, "worker_id").id(m.host, "host").id(m.request_id, "request_id");
  c.id(m.session_id, "session_id").count(m.pid, 1LL << 31, "pid");
  c.count(m.requests_done, 1LL << 50, "requests_done").count(m.bad_messages, 1LL << 50, "bad_messages");
  if (c.ok() && m.busy && m.request_id.empty()) return "busy without a request_id";
  return c.why();
}

std::string problemIn(const grtc_msgs::exec_request_t& m) {
  Check c;
  c.header(m.header).nonEmpty(m.session_id, "session_id").nonEmpty(m.exec_id, "exec_id");
  c.text(m.label, "label", L::kMaxText).count(m.start_state_id, 1LL << 50, "start_state_id");
  c.count(m.num_controls, L::kMaxControls, "num_controls").finiteRows(m.controls, "controls", 10);
  c.finiteAll(m.durations_s, "durations_s", 1000);
  for (double d : m.durations_s)
    if (c.ok() && d <= 0) return fmt::format("durations_s: {} is not positive", d);
  return c.why();
}

std::string problemIn(const grtc_msgs::exec_status_t& m) {
  using S = grtc_msgs::exec_status_t;
  Check c;
  c.header(m.header).nonEmpty(m.exec_id, "exec_id").id(m.session_id, "session_id");
  c.oneOf(m.state, {S::STATE_RUNNING, S::STATE_DONE, S::STATE_REFUSED, S::STATE_FAILED}, "state");
  c.text(m.reason, "reason", L::kMaxText).count(m.controls_total, L::kMaxControls, "controls_total");
  c.count(m.controls_done, m.controls_total, "controls_done").count(m.result_state_id, 1LL << 50, "result_state_id");
  return c.why();
}

std::string problemIn(const grtc_msgs::session_status_t& m) {
  Check c;
  c.header(m.header).nonEmpty(m.session_id, "session_id").id(m.scene_id, "scene_id").nonEmpty(m.state, "state");
  c.text(m.source, "source", L::kMaxText).count(m.action_index, 100000, "action_index").text(m.action, "action", L::kMaxText);
  c.nonNegative(m.phase_elapsed_s, "phase_elapsed_s").nonNegative(m.phase_budget_s, "phase_budget_s");
  c.nonNegative(m.session_elapsed_s, "session_elapsed_s").nonNegative(m.session_budget_s, "session_budget_s");
  c.count(m.proposed_actions, 100000, "proposed_actions").count(m.successful_actions, m.proposed_actions, "successful_actions");
  c.nonNegative(m.guidance_time_s, "guidance_time_s").text(m.failure_reason, "failure_reason", L::kMaxText);
  c.text(m.log_path, "log_path", L::kMaxText).count(m.num_active, L::kMaxActive, "num_active");
  for (const auto& s : m.active_requests) c.nonEmpty(s, "active_requests");
  for (const auto& s : m.active_workers) c.nonEmpty(s, "active_workers");
  return c.why();
}

// Unit quaternions within this tolerance (mocap systems normalise theirs).
std::string quaternionProblem(const std::vector<std::vector<double>>& poses, const char* field) {
  for (const auto& p : poses) {
    if (p.size() != 7) return fmt::format("{}: a pose has {} numbers, not 7", field, p.size());
    const double n = std::sqrt(p[3] * p[3] + p[4] * p[4] + p[5] * p[5] + p[6] * p[6]);
    if (std::fabs(n - 1.0) > 1e-3) return fmt::format("{}: quaternion norm {} is not 1", field, n);
  }
  return "";
}

std::string problemIn(const grtc_msgs::observed_state_t& m) {
  Check c;
  c.header(m.header).id(m.session_id, "session_id").id(m.exec_id, "exec_id").nonEmpty(m.scene_id, "scene_id");
  c.count(m.based_on_state_id, 1LL << 50, "based_on_state_id").count(m.observation_id, 1LL << 50, "observation_id");
  if (c.ok() && m.observed_utime <= 0) return fmt::format("observed_utime: {} is not positive", m.observed_utime);
  for (double v : m.robot_pose) c.finite(v, "robot_pose");
  c.count(m.num_objects, L::kMaxObjects, "num_objects").finiteRows(m.object_poses, "object_poses", L::kMaxMagnitude);
  for (const auto& n : m.object_names) c.nonEmpty(n, "object_names");
  if (!c.ok()) return c.why();
  return quaternionProblem(m.object_poses, "object_poses");
}

std::string problemIn(const grtc_msgs::estop_t& m) {
  using E = grtc_msgs::estop_t;
  Check c;
  c.header(m.header).oneOf(m.command, {E::COMMAND_ENGAGE, E::COMMAND_RESET}, "command").text(m.reason, "reason", L::kMaxText);
  return c.why();
}

std::string problemIn(const grtc_msgs::bridge_status_t& m) {
  using B = grtc_msgs::bridge_status_t;
  Check c;
  c.header(m.header).nonEmpty(m.backend, "backend").oneOf(m.state, {B::STATE_IDLE, B::STATE_EXECUTING, B::STATE_ESTOP}, "state");
  c.id(m.session_id, "session_id").id(m.exec_id, "exec_id").count(m.controls_total, L::kMaxControls, "controls_total");
  c.count(m.controls_done, m.controls_total, "controls_done");
  for (double v : m.twist) c.finite(v, "twist");
  c.nonNegative(m.deviation_m, "deviation_m", L::kMaxMagnitude).count(m.executed, 1LL << 50, "executed");
  c.count(m.refused, 1LL << 50, "refused").text(m.last_refusal, "last_refusal", L::kMaxText);
  return c.why();
}

std::string problemIn(const grtc_msgs::robot_twist_t& m) {
  Check c;
  c.header(m.header).finite(m.vx, "vx").finite(m.vy, "vy").finite(m.wz, "wz");
  c.nonNegative(m.valid_for_s, "valid_for_s", 60.0);
  return c.why();
}

std::string problemIn(const grtc_msgs::mocap_t& m) {
  Check c;
  c.header(m.header);
  if (c.ok() && m.capture_utime <= 0) return fmt::format("capture_utime: {} is not positive", m.capture_utime);
  c.count(m.num_bodies, L::kMaxObjects + 1, "num_bodies").finiteRows(m.poses, "poses", L::kMaxMagnitude);
  for (const auto& n : m.body_ids) c.nonEmpty(n, "body_ids");
  if (!c.ok()) return c.why();
  return quaternionProblem(m.poses, "poses");
}

}  // namespace grtc::msg
