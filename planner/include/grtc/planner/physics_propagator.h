// OMPL's single entry point to physics: hold a twist for a duration in MuJoCo,
// starting from the exact snapshot stored in the start state.
#pragma once

#include <ompl/control/SpaceInformation.h>
#include <ompl/control/StatePropagator.h>

#include <memory>

#include "grtc/planner/physics_state_space.h"
#include "grtc/planner/plan.h"
#include "grtc/sim/world.h"

namespace grtc::planner {

namespace oc = ompl::control;

class PhysicsPropagator : public oc::StatePropagator {
 public:
  /// `world` is this planner's own mjData; one planner per thread. A motion
  /// ends early, at the goal, as soon as `goal_reached` holds after a step.
  PhysicsPropagator(const oc::SpaceInformationPtr& si, std::shared_ptr<const PhysicsStateSpace> space,
                    std::shared_ptr<sim::World> world, WorldGoalTest goal_reached);

  void propagate(const ob::State* state, const oc::Control* control, double duration,
                 ob::State* result) const override;

  using Observer = std::function<void(const mjtNum* start, const sim::Twist&, int steps)>;
  void setObserver(Observer observer) { observer_ = std::move(observer); }

  long long propagations() const { return propagations_; }
  long long validPropagations() const { return valid_propagations_; }

 private:
  std::shared_ptr<const PhysicsStateSpace> space_;
  std::shared_ptr<sim::World> world_;
  WorldGoalTest goal_reached_;
  Observer observer_;
  mutable long long propagations_ = 0;
  mutable long long valid_propagations_ = 0;
};

/// Valid when the motion that produced the state broke no rule (checked at
/// every physics step during propagation).
class PhysicsValidityChecker : public ob::StateValidityChecker {
 public:
  explicit PhysicsValidityChecker(const ob::SpaceInformationPtr& si) : ob::StateValidityChecker(si) {}
  bool isValid(const ob::State* state) const override;
};

/// Twist of a RealVectorControlSpace(3) control: vx, vy, wz.
sim::Twist twistOf(const oc::Control* control);

}  // namespace grtc::planner
