// The robot bridge's own safety rules, applied to whatever it is sent
// (docs/bridge.md): twist and acceleration limits, a workspace for the base,
// and the checks that decide whether a plan may run at all.
//
// Plans are refused whole rather than clamped: a plan the planner verified at
// one speed is a different motion at another.
//
// Plain geometry only (library grtc_bridge_safety): no physics, no planner,
// no bus, so the rules that stop a robot stand on nothing that can fail
// under them.
#pragma once

#include <string>
#include <vector>

#include "grtc/common/angles.h"
#include "grtc/common/motion.h"

namespace grtc::bridge {

/// An axis-aligned rectangle for the robot base origin, world frame, metres.
struct Workspace {
  double x_min = 0, x_max = 0, y_min = 0, y_max = 0;
  bool contains(double x, double y) const { return x >= x_min && x <= x_max && y >= y_min && y <= y_max; }
  bool empty() const { return !(x_max > x_min && y_max > y_min); }
};

/// Default workspace: the box holding the base's start pose and every base
/// pose that puts the gripper (at `gripper_in_base` in the base frame) in or
/// just in front of the shelf interior `shelf` with the base turned up to 90
/// degrees, grown by `margin_m`. A lab sets its own.
Workspace defaultWorkspace(const Workspace& shelf, const Pose2& gripper_in_base, const Pose2& start_base,
                           double margin_m = 0.3);

struct SafetyLimits {
  double max_linear_mps = 0.15;    ///< |(vx, vy)|; the planner's push bound is 0.1 per axis (0.141 diagonal)
  double max_angular_rps = 0.15;   ///< |wz|
  double max_linear_accel = 2.0;   ///< m/s^2: commands ramp at most this fast
  double max_angular_accel = 4.0;  ///< rad/s^2
  double max_plan_s = 600.0;       ///< longer plans are refused
  double max_request_age_s = 10.0; ///< requests published longer ago are stale
  Workspace workspace;             ///< empty: defaultWorkspace() of the scene and start
};
/// Throws InputError naming the field unless every value is usable.
void validate(const SafetyLimits& limits);

/// Why a plan may not run ("" if it may): "empty_plan", "twist_limit",
/// "plan_too_long", with a detail line for the log.
struct Refusal {
  std::string reason;
  std::string detail;
  bool refused() const { return !reason.empty(); }
};
Refusal checkPlanLimits(const Plan& plan, const SafetyLimits& limits);

/// Ramps the commanded twist towards a target within the acceleration
/// limits and clamps it within the twist limits.
class TwistLimiter {
 public:
  explicit TwistLimiter(const SafetyLimits& limits) : limits_(limits) {}
  /// The twist to command for the next `dt_s`, heading for `target`.
  Twist next(const Twist& target, double dt_s);
  /// An e-stop: the next command starts from zero.
  void reset() { current_ = {}; }
  const Twist& current() const { return current_; }

 private:
  const SafetyLimits& limits_;
  Twist current_{};
};

}  // namespace grtc::bridge
