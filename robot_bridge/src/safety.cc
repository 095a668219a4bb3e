#include "grtc/bridge/safety.h"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <numbers>

#include "grtc/common/errors.h"

namespace grtc::bridge {

constexpr double kPi = std::numbers::pi;

Workspace defaultWorkspace(const Workspace& s, const Pose2& g, const Pose2& start_base, double margin_m) {
  // Every base pose that puts the gripper between 0.3 m in front of the
  // shelf and its back wall with the base turned up to 90 degrees either way
  // (approaches turn the base about the object), and the start.
  Workspace w{start_base.x, start_base.x, start_base.y, start_base.y};
  for (double gx : {s.x_min - 0.3, s.x_max})
    for (double gy : {s.y_min, s.y_max})
      for (double yaw : {-kPi / 2, -kPi / 4, 0.0, kPi / 4, kPi / 2}) {
        const double c = std::cos(yaw), sn = std::sin(yaw);
        const double bx = gx - (c * g.x - sn * g.y), by = gy - (sn * g.x + c * g.y);
        w.x_min = std::min(w.x_min, bx), w.x_max = std::max(w.x_max, bx);
        w.y_min = std::min(w.y_min, by), w.y_max = std::max(w.y_max, by);
      }
  w.x_min -= margin_m, w.x_max += margin_m, w.y_min -= margin_m, w.y_max += margin_m;
  return w;
}

void validate(const SafetyLimits& l) {
  requirePositive(l.max_linear_mps, "--max-linear");
  requirePositive(l.max_angular_rps, "--max-angular");
  requirePositive(l.max_linear_accel, "--max-linear-accel");
  requirePositive(l.max_angular_accel, "--max-angular-accel");
  requirePositive(l.max_plan_s, "max_plan_s");
  requirePositive(l.max_request_age_s, "--max-request-age");
  const Workspace& w = l.workspace;
  const bool unset = w.x_min == 0 && w.x_max == 0 && w.y_min == 0 && w.y_max == 0;
  if (!unset && (w.empty() || !std::isfinite(w.x_min + w.x_max + w.y_min + w.y_max)))
    throw InputError(fmt::format("--workspace: {},{},{},{} is not a rectangle (x_min,x_max,y_min,y_max)",
                                   l.workspace.x_min, l.workspace.x_max, l.workspace.y_min, l.workspace.y_max));
}

Refusal checkPlanLimits(const Plan& plan, const SafetyLimits& limits) {
  if (plan.controls.empty()) return {"empty_plan", "no controls"};
  if (plan.controls.size() != plan.durations_s.size()) return {"malformed_plan", "controls and durations differ in number"};
  double total = 0;
  // A little slack: controls at the planner's bound arrive through a text
  // or binary round trip.
  constexpr double kSlack = 1e-9;
  for (size_t i = 0; i < plan.controls.size(); ++i) {
    const Twist& t = plan.controls[i];
    const double linear = std::hypot(t.vx, t.vy);
    if (linear > limits.max_linear_mps + kSlack)
      return {"twist_limit", fmt::format("control {}: linear speed {:.3f} m/s, limit {:.3f}", i, linear, limits.max_linear_mps)};
    if (std::fabs(t.wz) > limits.max_angular_rps + kSlack)
      return {"twist_limit",
              fmt::format("control {}: angular speed {:.3f} rad/s, limit {:.3f}", i, std::fabs(t.wz), limits.max_angular_rps)};
    total += plan.durations_s[i];
  }
  if (total > limits.max_plan_s)
    return {"plan_too_long", fmt::format("{:.1f} s of motion, at most {:.1f} s", total, limits.max_plan_s)};
  return {};
}

namespace {

double approach(double from, double to, double max_step) {
  return from + std::clamp(to - from, -max_step, max_step);
}

}  // namespace

Twist TwistLimiter::next(const Twist& target, double dt_s) {
  // Clamp the target first, then ramp: the ramp never overshoots it.
  Twist goal = target;
  const double linear = std::hypot(goal.vx, goal.vy);
  if (linear > limits_.max_linear_mps) {
    const double k = limits_.max_linear_mps / linear;
    goal.vx *= k, goal.vy *= k;
  }
  goal.wz = std::clamp(goal.wz, -limits_.max_angular_rps, limits_.max_angular_rps);
  // The linear ramp acts on the velocity vector so a diagonal change is not
  // faster than a straight one.
  const double dvx = goal.vx - current_.vx, dvy = goal.vy - current_.vy;
  const double dv = std::hypot(dvx, dvy), max_dv = limits_.max_linear_accel * dt_s;
  if (dv > max_dv) {
    current_.vx += dvx * max_dv / dv;
    current_.vy += dvy * max_dv / dv;
  } else {
    current_.vx = goal.vx, current_.vy = goal.vy;
  }
  current_.wz = approach(current_.wz, goal.wz, limits_.max_angular_accel * dt_s);
  return current_;
}

}  // namespace grtc::bridge
