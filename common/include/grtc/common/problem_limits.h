// Bounds of the problem shared by the planning core and the wire checks
// (the messages are validated against them without linking the planner).
#pragma once

namespace grtc {

/// Largest shelf clearance a plan may ask for (the shelf is 0.584 m wide).
inline constexpr double kMaxShelfClearanceM = 0.05;

/// A push action's target disc: the paper's d = 0.2 m gives the default radius;
/// an operator may choose one within the bounds (smaller than an object's
/// footprint is not a target, larger than half the shelf is no guidance).
inline constexpr double kDefaultTargetRadiusM = 0.1;
inline constexpr double kMinTargetRadiusM = 0.02;
inline constexpr double kMaxTargetRadiusM = 0.3;

}  // namespace grtc
