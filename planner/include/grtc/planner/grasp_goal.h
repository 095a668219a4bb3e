// The reach goal: the goal object between the fingers (sim/grasp.h), tested on
// the planner's state. Sampleable, so RRT's goal bias steers towards grasping
// poses around where the goal object started.
#pragma once

#include <ompl/base/goals/GoalSampleableRegion.h>
#include <ompl/util/RandomNumbers.h>

#include "grtc/planner/physics_state_space.h"

namespace grtc::planner {

class GraspGoal : public ob::GoalSampleableRegion {
 public:
  /// `start` provides the object positions that sampled goal states copy.
  GraspGoal(const ob::SpaceInformationPtr& si, const ob::State* start);
  ~GraspGoal() override;

  /// 0 when grasped; otherwise the gripper-frame distance of the goal object
  /// from the middle of the grasp window (never below 1 mm).
  double distanceGoal(const ob::State* state) const override;
  /// Decided by the grasp predicate itself, not by a distance threshold.
  bool isSatisfied(const ob::State* state, double* distance) const override;
  bool isSatisfied(const ob::State* state) const override { return isSatisfied(state, nullptr); }
  void sampleGoal(ob::State* state) const override;
  unsigned int maxSampleCount() const override { return 1u << 30; }

 private:
  const PhysicsStateSpace* space_;
  ob::State* start_;
  mutable ompl::RNG rng_;
};

}  // namespace grtc::planner
