#include "grtc/sim/grasp.h"

#include <cmath>

namespace grtc::sim {

Pose2 gripperPoseOf(const Scene& scene, const Pose2& b) {
  const Pose2& g = scene.gripperInBase();
  const double c = std::cos(b.yaw), s = std::sin(b.yaw);
  return {b.x + c * g.x - s * g.y, b.y + s * g.x + c * g.y, wrapAngle(b.yaw + g.yaw)};
}

GraspStatus graspStatusOf(const Scene& scene, const Pose2& robot_base, double goal_x, double goal_y,
                          const GraspTolerance& tol) {
  const Pose2 g = gripperPoseOf(scene, robot_base);
  const double dx = goal_x - g.x, dy = goal_y - g.y;
  const double c = std::cos(g.yaw), s = std::sin(g.yaw);
  GraspStatus st;
  st.depth_m = c * dx + s * dy;
  st.lateral_m = -s * dx + c * dy;
  const GripperGeometry& gg = scene.gripper();
  const double r = scene.goal().footprint_radius_m;
  st.laterally_inside =
      std::abs(st.lateral_m) + r <= gg.inner_half_gap_m + tol.lateral_play_m - tol.lateral_margin_m;
  st.depth_inside = st.depth_m - r >= gg.palm_x_m - tol.lateral_play_m + tol.depth_margin_m &&
                    st.depth_m + r <= gg.tip_x_m - tol.depth_margin_m;
  return st;
}

double graspDepthTarget(const Scene& scene) {
  const GripperGeometry& gg = scene.gripper();
  const double r = scene.goal().footprint_radius_m;
  return 0.5 * ((gg.palm_x_m + r) + (gg.tip_x_m - r));
}

}  // namespace grtc::sim
