// Random shelf scenes of the paper's kind, and the straight-reach corridor.
//
// generateScene() draws a cluttered shelf like the paper's benchmark
// (facts.md): 6 cm cylinders, the goal near the back wall, the others spread
// over the back two thirds of the shelf, and at least one of them in the way
// of a straight reach. The result depends only on (seed, num_objects): the
// random numbers come from std::mt19937_64, whose output the C++ standard
// fixes, turned into doubles by our own arithmetic (std::uniform_real_distribution
// differs between standard libraries). Rules and usage: docs/scenes.md.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "grtc/common/angles.h"
#include "grtc/sim/scene_spec.h"

namespace grtc::sim {

/// Where generated objects go (object centres, world frame, metres).
struct GeneratorRules {
  static constexpr double kGoalXMin = 1.66;       ///< goal near the back wall
  static constexpr double kGoalXMax = 1.76;
  static constexpr double kOthersXMin = 1.44;     ///< the others: back two thirds
  static constexpr double kOthersXMax = 1.76;
  static constexpr double kWallMarginM = 0.005;   ///< gap between an object and a wall
  static constexpr double kMinCentreDistM = 0.065;  ///< tightest paper spacing is ~0.06
  static constexpr int kMinObjects = 1;
  static constexpr int kMaxObjects = 30;
  /// Position draws allowed in total (over all restarts) before giving up
  /// with std::runtime_error; a scene is restarted when an object finds no
  /// free place or nothing blocks the straight reach.
  static constexpr int kMaxDraws = 100000;
};

/// Half the span across the outer faces of the open fingers (scene_spec.cc:
/// fingers centred at +-0.04525 m, 0.006 m half-thick).
inline constexpr double kFingerOuterHalfSpanM = 0.05125;

/// The strip swept by the gripper driving in a straight line, at yaw 0, from
/// its start point to the goal centre. An object blocks the reach when its
/// footprint enters the strip before the goal: its centre lies within
/// kFingerOuterHalfSpanM + radius of the segment, and its projection on the
/// segment falls short of the goal centre.
class ReachCorridor {
 public:
  ReachCorridor(double start_x, double start_y, double goal_x, double goal_y);
  /// True when a disc of radius `radius_m` at (x, y) blocks the reach.
  bool blocks(double x, double y, double radius_m) const;

 private:
  double sx_, sy_, dx_, dy_, length2_;
};

/// The corridor from the spec's start gripper point to its goal object.
/// Throws InputError when spec.goal_name names no object.
ReachCorridor reachCorridor(const SceneSpec& spec);

/// Names of the non-goal objects of `spec` that block the straight reach.
std::vector<std::string> corridorBlockers(const SceneSpec& spec);

/// A random cluttered scene. Objects are named "obj_0" .. "obj_{K-1}";
/// obj_0 is always the goal (the name is only an id). With K >= 2, at least
/// one object blocks the straight reach. The robot starts at the SceneSpec
/// default. Throws InputError when num_objects is outside [1, 30] and
/// std::runtime_error when the objects cannot be placed within the draw budget.
SceneSpec generateScene(uint64_t seed, int num_objects = 10);

/// The bundled scenes/easy.xml: the goal 0.35 m straight ahead of the start
/// gripper point, three other objects well off its way.
SceneSpec easyScene();

}  // namespace grtc::sim
