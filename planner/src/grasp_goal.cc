#include "grtc/planner/grasp_goal.h"

#include <algorithm>
#include <cmath>

#include "grtc/sim/grasp.h"

namespace grtc::planner {

GraspGoal::GraspGoal(const ob::SpaceInformationPtr& si, const ob::State* start)
    : ob::GoalSampleableRegion(si),
      space_(si->getStateSpace()->as<PhysicsStateSpace>()),
      start_(si->cloneState(start)) {
  setThreshold(0.0);
}

GraspGoal::~GraspGoal() { si_->freeState(start_); }

bool GraspGoal::isSatisfied(const ob::State* state, double* distance) const {
  const double d = distanceGoal(state);
  if (distance) *distance = d;
  return d == 0.0;
}

double GraspGoal::distanceGoal(const ob::State* state) const {
  const sim::Scene& scene = space_->scene();
  const double* pos = PhysicsStateSpace::objectPositions(state);
  const int g = scene.goalIndex();
  const sim::GraspStatus st =
      sim::graspStatusOf(scene, PhysicsStateSpace::robotPose(state), pos[2 * g], pos[2 * g + 1]);
  if (st.reached()) return 0.0;
  const double depth_error = st.depth_m - sim::graspDepthTarget(scene);
  return std::max(1e-3, std::hypot(depth_error, st.lateral_m));
}

void GraspGoal::sampleGoal(ob::State* state) const {
  si_->copyState(state, start_);
  const sim::Scene& scene = space_->scene();
  const double* pos = PhysicsStateSpace::objectPositions(start_);
  const int g = scene.goalIndex();
  // A gripper pose that holds the goal at the grasp depth, facing into the
  // shelf (+x) within +-0.35 rad, with a little lateral play.
  const double yaw = rng_.uniformReal(-0.35, 0.35);
  const double depth = sim::graspDepthTarget(scene);
  const double lateral = rng_.uniformReal(-0.005, 0.005);
  const double c = std::cos(yaw), s = std::sin(yaw);
  const double gx = pos[2 * g] - c * depth + s * lateral;
  const double gy = pos[2 * g + 1] - s * depth - c * lateral;
  // Base pose from gripper pose: undo the base-to-gripper offset.
  const Pose2& off = scene.gripperInBase();
  const double byaw = yaw - off.yaw;
  const double bc = std::cos(byaw), bs = std::sin(byaw);
  auto* r = PhysicsStateSpace::robot(state);
  r->setXY(gx - (bc * off.x - bs * off.y), gy - (bs * off.x + bc * off.y));
  r->setYaw(wrapAngle(byaw));
}

}  // namespace grtc::planner
