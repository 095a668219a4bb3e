// The "goal in the gripper" predicate, computed in the gripper frame.
//
// A pure function of the robot base pose and the goal object's position, so the
// planner's goal test and the simulator agree exactly (facts.md: the original's
// 7 cm distance test accepted objects outside the fingers).
#pragma once

#include "grtc/common/angles.h"
#include "grtc/sim/scene.h"

namespace grtc::sim {

/// Goal object relative to the gripper, and whether it counts as grasped.
struct GraspStatus {
  double depth_m = 0.0;    ///< gripper-frame x of the object centre
  double lateral_m = 0.0;  ///< gripper-frame y of the object centre
  bool laterally_inside = false;
  bool depth_inside = false;
  bool reached() const { return laterally_inside && depth_inside; }
};

/// Tolerances of the predicate (see docs/physics.md).
struct GraspTolerance {
  double lateral_play_m = 2e-3;  ///< allowed beyond exact clearance (contact penetration)
  /// Margins that make the predicate stricter, for plans a robot executes:
  /// the object's footprint this far inside the palm face and the fingertips,
  /// and this much nearer the middle of the finger gap than the play allows.
  /// A plan that stops where the goal just counts as grasped misses it on a
  /// robot whose objects sit a few mm from where the model has them.
  double depth_margin_m = 0.0;
  double lateral_margin_m = 0.0;
};

/// Gripper reference pose (world) for a robot base pose.
Pose2 gripperPoseOf(const Scene& scene, const Pose2& robot_base);

/// Inside laterally: the footprint fits the finger gap. Inside in depth: the
/// whole footprint lies between the palm face and the fingertips.
GraspStatus graspStatusOf(const Scene& scene, const Pose2& robot_base, double goal_x, double goal_y,
                          const GraspTolerance& tol = {});

/// Mid-point of the depth window: where a grasping pose puts the object centre.
double graspDepthTarget(const Scene& scene);

}  // namespace grtc::sim
