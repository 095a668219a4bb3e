// Rewrites model settings that PhysicsConfig does not carry (the robot's
// inertia and base servos, the friction cone, the solver, multi-point convex
// contacts),
// to measure alternatives without editing scene_spec.cc and rebuilding.
//
// Works on MJCF written by sim::toMjcf and on hand-written files with the
// same layout (one <option .../> element, one <inertial> in body "robot", one
// <velocity> actuator per base axis); throws InputError when one is missing.
#pragma once

#include <optional>
#include <string>

namespace grtc::bench {

struct RobotServo {
  double mass_kg = 0.0;        ///< base mass; the centre of mass goes on the yaw axis
  double yaw_inertia = 0.0;    ///< kg m^2 about the yaw axis
  double kv_linear = 0.0;      ///< N per m/s
  double kv_yaw = 0.0;         ///< N m per rad/s
  double force_limit_n = 0.0;  ///< per linear axis
  double torque_limit_nm = 0.0;
};

struct ModelOverrides {
  std::optional<RobotServo> servo;
  std::optional<std::string> cone;    ///< "pyramidal" or "elliptic"
  std::optional<std::string> solver;  ///< "Newton", "CG" or "PGS"
  std::optional<bool> multiccd;     ///< MuJoCo's multi-point convex collision flag
  bool empty() const { return !servo && !cone && !solver && !multiccd; }
};

std::string withOverrides(const std::string& mjcf, const ModelOverrides& o, const std::string& label);

}  // namespace grtc::bench
