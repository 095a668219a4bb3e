#include "grtc/planner/grasp_goal.h"

#include <algorithm>
#include <cmath>

#include "grtc/sim/grasp.h"

namespace grtc::planner {

Pose2 basePoseFor(const sim::Scene& scene, const Pose2& gripper) {
  const Pose2& off = scene.gripperInBase();
  const double yaw = gripper.yaw - off.yaw;
  const double c = std::cos(yaw), s = std::sin(yaw);
  return {gripper.x - (c * off.x - s * off.y), gripper.y - (s * off.x + c * off.y), wrapAngle(yaw)};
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
  const sim::Scene& scene = space_->scene();
  const double* pos = PhysicsStateSpace::objectPositions(start_);
  const int g = scene.goalIndex();
  // A gripper pose that holds the goal at the grasp depth, facing into the
  // shelf (+x) within +-0.35 rad, with a little lateral play.
  const double yaw = rng_.uniformReal(-0.35, 0.35);
  const double depth = sim::graspDepthTarget(scene);
  const double lateral = rng_.uniformReal(-0.005, 0.005);
  const double c = std::cos(yaw), s = std::sin(yaw);
  const Pose2 gripper{pos[2 * g] - c * depth + s * lateral, pos[2 * g + 1] - s * depth - c * lateral, yaw};
  sampleWithBase(state, basePoseFor(scene, gripper));
}

}  // namespace grtc::planner
