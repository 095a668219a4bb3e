// Bounds of the problem shared by the planning core and the wire checks
// (the messages are validated against them without linking the planner).
#pragma once

namespace grtc {

/// Largest shelf clearance a plan may ask for (the shelf is 0.584 m wide).
inline constexpr double kMaxShelfClearanceM = 0.05;

}  // namespace grtc
