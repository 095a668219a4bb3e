// Common base of GRTC's goals (reach, approach, push): sampleable regions on
// the RTC state whose distanceGoal() is exactly 0 inside and positive outside,
// so membership is decided by the predicate, never by a threshold.
#pragma once

#include <ompl/base/goals/GoalSampleableRegion.h>
#include <ompl/util/RandomNumbers.h>

#include "grtc/planner/physics_state_space.h"

namespace grtc::planner {

class PhysicsGoal : public ob::GoalSampleableRegion {
 public:
  /// `start` provides the object positions that sampled goal states copy.
  PhysicsGoal(const ob::SpaceInformationPtr& si, const ob::State* start);
  ~PhysicsGoal() override;

  bool isSatisfied(const ob::State* state, double* distance) const override;
  bool isSatisfied(const ob::State* state) const override { return isSatisfied(state, nullptr); }
  unsigned int maxSampleCount() const override { return 1u << 30; }

 protected:
  /// Copies the start state and puts the robot base at `base`.
  void sampleWithBase(ob::State* state, const Pose2& base) const;

  const PhysicsStateSpace* space_;
  ob::State* start_;
  mutable ompl::RNG rng_;
};

}  // namespace grtc::planner
