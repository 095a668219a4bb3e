#include "grtc/planner/physics_propagator.h"

#include <ompl/control/spaces/RealVectorControlSpace.h>

namespace grtc::planner {

sim::Twist twistOf(const oc::Control* control) {
  const double* u = control->as<oc::RealVectorControlSpace::ControlType>()->values;
  return {u[0], u[1], u[2]};
}

PhysicsPropagator::PhysicsPropagator(const oc::SpaceInformationPtr& si,
                                     std::shared_ptr<const PhysicsStateSpace> space,
                                     std::shared_ptr<sim::World> world, WorldGoalTest goal_reached)
    : oc::StatePropagator(si),
      space_(std::move(space)),
      world_(std::move(world)),
      goal_reached_(std::move(goal_reached)) {}

void PhysicsPropagator::propagate(const ob::State* state, const oc::Control* control,
                                  double duration, ob::State* result) const {
  space_->writeToWorld(state, *world_);
  const sim::Twist twist = twistOf(control);
  const sim::RolloutResult r = world_->applyTwistUntil(twist, duration, goal_reached_);
  if (observer_) observer_(PhysicsStateSpace::snapshot(state)->values, twist, r.steps);
  space_->readFromWorld(*world_, result, r.violation, r.steps);
  ++propagations_;
  if (r.valid()) ++valid_propagations_;
}

bool PhysicsValidityChecker::isValid(const ob::State* state) const {
  // The base bounds only shape sampling: a turned base legitimately leaves
  // them while its gripper is in the shelf.
  return PhysicsStateSpace::snapshot(state)->violation == static_cast<int>(sim::Violation::kNone);
}

}  // namespace grtc::planner
