#include "grtc/planner/physics_goal.h"

namespace grtc::planner {

PhysicsGoal::PhysicsGoal(const ob::SpaceInformationPtr& si, const ob::State* start)
    : ob::GoalSampleableRegion(si),
      space_(si->getStateSpace()->as<PhysicsStateSpace>()),
      start_(si->cloneState(start)) {
  setThreshold(0.0);
}

PhysicsGoal::~PhysicsGoal() { si_->freeState(start_); }

bool PhysicsGoal::isSatisfied(const ob::State* state, double* distance) const {
  const double d = distanceGoal(state);
  if (distance) *distance = d;
  return d == 0.0;
}

void PhysicsGoal::sampleWithBase(ob::State* state, const Pose2& base) const {
  si_->copyState(state, start_);
  auto* r = PhysicsStateSpace::robot(state);
  r->setXY(base.x, base.y);
  r->setYaw(wrapAngle(base.yaw));
}

}  // namespace grtc::planner
