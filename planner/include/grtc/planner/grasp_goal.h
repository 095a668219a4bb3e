// The reach goal: the goal object between the fingers (sim/grasp.h), tested on
// the planner's state. Sampleable, so RRT's goal bias steers towards grasping
// poses around where the goal object started.
#pragma once

#include "grtc/planner/physics_goal.h"

namespace grtc::planner {

class GraspGoal : public PhysicsGoal {
 public:
  using PhysicsGoal::PhysicsGoal;

  /// 0 when grasped; otherwise the gripper-frame distance of the goal object
  /// from the middle of the grasp window (never below 1 mm).
  double distanceGoal(const ob::State* state) const override;
  void sampleGoal(ob::State* state) const override;
};

/// The base pose that puts the gripper reference point at `gripper`.
Pose2 basePoseFor(const sim::Scene& scene, const Pose2& gripper);

}  // namespace grtc::planner
