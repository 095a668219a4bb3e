// The robot's motion as every layer exchanges it: a base twist and a plan of
// held twists. Plain data: the bridge's safety checks and the wire format use
// it without the physics.
#pragma once

#include <numeric>
#include <vector>

namespace grtc {

/// A world-frame base twist: m/s, m/s, rad/s.
struct Twist {
  double vx = 0.0;
  double vy = 0.0;
  double wz = 0.0;
};

/// A sequence of twists, each held for its duration (docs/plan_format.md).
struct Plan {
  std::vector<Twist> controls;
  std::vector<double> durations_s;  ///< how long each control is held
  double totalDuration() const { return std::accumulate(durations_s.begin(), durations_s.end(), 0.0); }
};

}  // namespace grtc
