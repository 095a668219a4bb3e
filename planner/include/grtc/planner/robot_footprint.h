// The robot's footprint in the object height band, and the planar volume it
// sweeps along a sequence of base poses.
//
// Pure geometry for the straight-line heuristic (straight_line_heuristic.h):
// the paper's V_swept without any physics. Objects are discs (centre and
// footprint radius), the robot a set of oriented rectangles: the robot box
// geoms whose height range meets the objects' (a forearm passing above the
// objects does not block them).
#pragma once

#include <string>
#include <vector>

#include "grtc/common/angles.h"
#include "grtc/sim/scene.h"

namespace grtc::planner {

/// An oriented rectangle in the plane: centre, half sizes along its own axes
/// and the yaw of its x axis (metres, radians; frame given by its owner).
struct Rect2 {
  double cx = 0.0, cy = 0.0;
  double half_x = 0.0, half_y = 0.0;
  double yaw = 0.0;
};

/// Distance from the point (x, y) to the rectangle; 0 on or inside it.
double distanceToRect(const Rect2& rect, double x, double y);

/// The robot geoms that can touch an object, as rectangles in the base frame.
struct RobotFootprint {
  std::vector<Rect2> rects;        ///< base frame (base at the origin, yaw 0)
  std::vector<std::string> geoms;  ///< geom names, in the order of `rects`
  double band_z_min = 0.0;         ///< object height band, world z, metres
  double band_z_max = 0.0;
  double reach_m = 0.0;  ///< farthest rectangle corner from the base origin
};

/// Robot box geoms (GeomRole::kRobot) whose world z-extent in the scene's
/// start state meets the object height band [table top, table top + the
/// tallest object's height]; the table top is the lowest object bottom. A
/// tilted box is represented by the rectangle bounding its projection.
/// Throws InputError when no robot geom qualifies (nothing could block).
RobotFootprint robotFootprint(const sim::Scene& scene);

/// Base poses from `from` to `to`, linear in position and in yaw, spaced so
/// that no footprint point (within `reach_m` of the base origin) moves more
/// than `step_m` and the yaw changes by at most `step_rad` between two poses.
/// Both ends are included.
std::vector<Pose2> interpolateStraight(const Pose2& from, const Pose2& to, double reach_m,
                                       double step_m, double step_rad);

/// The footprint placed at every pose of a motion, in the world frame.
class SweptVolume {
 public:
  SweptVolume() = default;
  SweptVolume(const RobotFootprint& footprint, std::vector<Pose2> base_poses);

  const std::vector<Pose2>& poses() const { return poses_; }
  bool empty() const { return rects_.empty(); }

  /// True when a disc of radius `r` at (x, y) meets the footprint at any pose.
  bool intersectsDisc(double x, double y, double r) const { return firstPoseMeeting(x, y, r) >= 0; }
  /// Index into poses() of the first pose whose footprint meets the disc, or -1.
  int firstPoseMeeting(double x, double y, double r) const;
  /// Distance from (x, y) to the nearest footprint rectangle (0 inside one).
  double distanceTo(double x, double y) const;

 private:
  struct WorldRect {
    double cx, cy, cos_yaw, sin_yaw, half_x, half_y;
  };
  static double distance(const WorldRect& w, double x, double y);

  std::vector<Pose2> poses_;
  std::vector<WorldRect> rects_;  ///< pose-major: rects_per_pose_ entries per pose
  int rects_per_pose_ = 0;
  double x_min_ = 0, x_max_ = 0, y_min_ = 0, y_max_ = 0;  ///< bounding box of rects_
};

}  // namespace grtc::planner
