// Small planar-geometry helpers used by the simulator and the planner.
#pragma once

#include <cmath>
#include <numbers>

namespace grtc {

/// Wraps an angle to (-pi, pi].
inline double wrapAngle(double a) {
  a = std::remainder(a, 2.0 * std::numbers::pi);
  return a <= -std::numbers::pi ? a + 2.0 * std::numbers::pi : a;
}

/// A planar pose: position in metres, yaw in radians (world frame, z up).
struct Pose2 {
  double x = 0.0;
  double y = 0.0;
  double yaw = 0.0;
};

}  // namespace grtc
