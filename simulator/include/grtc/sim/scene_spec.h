// A scene described by numbers, and its MJCF text.
//
// Generated scenes, test scenes and the bundled scenes are all written from a
// SceneSpec, so they share one robot model and one shelf (facts.md). Users may
// also write MJCF by hand following docs/scenes.md; the loader (scene.h) only
// relies on the conventions documented there, never on this writer.
#pragma once

#include <string>
#include <vector>

#include "grtc/common/angles.h"

namespace grtc::sim {

/// The paper's shelf and object numbers (facts.md), in the world frame.
struct ShelfDims {
  static constexpr double kTableTopZ = 0.4282;
  static constexpr double kInteriorXMin = 1.193;
  static constexpr double kInteriorXMax = 1.787;
  static constexpr double kInteriorYMin = -0.339;
  static constexpr double kInteriorYMax = 0.245;
  static constexpr double kWallThickness = 0.01;
  static constexpr double kWallHeight = 0.26;
  static constexpr double kCylinderRadius = 0.03;
  static constexpr double kCylinderHalfHeight = 0.05;
  static constexpr double kObjectMassKg = 10.0;
};

/// The robot's gripper reference point in the base frame (facts.md; the
/// original's -4 deg gripper yaw is treated as 0, documented in docs/scenes.md).
struct RobotDims {
  static constexpr double kGripperX = 1.268;
  static constexpr double kGripperY = -0.1785;
  static constexpr double kGripperZ = 0.4886;
};

enum class ObjectShape { kCylinder, kBox };

struct ObjectSpec {
  std::string name;                 ///< body name; ids in pictures and actions
  ObjectShape shape = ObjectShape::kCylinder;
  double x = 0.0, y = 0.0, yaw = 0.0;
  double radius_m = ShelfDims::kCylinderRadius;         ///< cylinders
  double half_x_m = 0.03, half_y_m = 0.03;              ///< boxes
  double half_height_m = ShelfDims::kCylinderHalfHeight;
  double mass_kg = ShelfDims::kObjectMassKg;
};

struct SceneSpec {
  std::string model_name = "grtc_scene";
  Pose2 robot_base{-0.22, 0.1315, 0.0};  ///< gripper just in front of the shelf
  std::vector<ObjectSpec> objects;
  std::string goal_name;                 ///< must name one of `objects`
  std::string comment;                   ///< written at the top (seed, generator)
};

/// A paper cylinder (facts.md sizes and mass) at (x, y).
ObjectSpec cylinderAt(const std::string& name, double x, double y);

/// The gripper reference point (world frame) for a robot base pose.
Pose2 gripperPoseForBase(const Pose2& base);
/// The robot base pose that puts the gripper reference point at `gripper`.
Pose2 basePoseForGripper(const Pose2& gripper);

/// A complete, self-contained MJCF document for the scene.
std::string toMjcf(const SceneSpec& spec);

}  // namespace grtc::sim
