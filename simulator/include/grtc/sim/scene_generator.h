// Random shelf scenes of the paper's kind, and the straight-reach corridor.
//
// generateScene() draws a cluttered shelf like the paper's benchmark
// (facts.md): 6 cm cylinders, the goal near the back wall, the others spread
// over the back two thirds of the shelf, and at least one of them in the way
// of a straight reach. The result depends only on (seed, options): the
// random numbers come from std::mt19937_64, whose output the C++ standard
// fixes, turned into doubles by our own arithmetic (std::uniform_real_distribution
// differs between standard libraries). Rules and usage: docs/scenes.md.
//
// generateScene(seed, K) draws the bundled benchmark's kind of scene (yaw 0,
// centres 6.5 cm apart, 5 mm from every wall, the robot outside the shelf);
// GeneratorOptions::realistic() (the grtc-scene default) draws what the
// original project's scene files hold: arbitrary yaw, touching neighbours,
// goals up to 2 mm from the back wall and the original robot start.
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

enum class YawMode {
  kZero,    ///< every object at yaw 0 (the bundled scenes/bench)
  kRandom,  ///< uniform in [-pi, pi), rounded to 1e-6 rad (as the MJCF prints it)
};

enum class RobotStart {
  kOutside,   ///< the SceneSpec default: base (-0.22, 0.1315, 0), gripper in front of the shelf
  kOriginal,  ///< the original project's: base at the origin, yaw 0; fingertips past the opening
};

/// The robot base pose a start names.
Pose2 robotStartPose(RobotStart start);

/// How generateScene draws. The defaults are the bundled benchmark's
/// (scenes/bench, exactly what generateScene(seed, K) draws); realistic() is
/// what `grtc-scene generate` uses unless told otherwise.
struct GeneratorOptions {
  static constexpr double kMinSpacingLowerM = 0.060;  ///< two radii: neighbours touch
  static constexpr double kMinSpacingUpperM = 0.2;
  static constexpr double kMarginUpperM = 0.05;       ///< wall margins: [0, 0.05]

  int num_objects = 10;  ///< [1, 30]; obj_0 is the goal
  YawMode yaw = YawMode::kZero;
  /// Smallest centre distance, [0.060, 0.2] m. Checked on the 0.1 mm grid the
  /// file holds, so no pair ends up closer; at 0.060 neighbours may touch.
  double min_spacing_m = GeneratorRules::kMinCentreDistM;
  /// Gap between the goal and the back wall at the goal's largest x, [0, 0.05] m.
  double goal_wall_margin_m = GeneratorRules::kWallMarginM;
  /// Smallest goal centre x; the largest is the paper's 1.76 or the back
  /// wall limit, whichever is smaller. Must leave a non-empty range.
  double goal_x_min_m = GeneratorRules::kGoalXMin;
  RobotStart robot_start = RobotStart::kOutside;

  /// Random yaw, 0.060 m spacing, goal wall margin 0.002 m, original start.
  static GeneratorOptions realistic(int num_objects = 10);
  bool operator==(const GeneratorOptions&) const = default;
};

/// Throws InputError naming the option (by its grtc-scene flag) and the value
/// when `options` is out of range.
void validateGeneratorOptions(const GeneratorOptions& options);

/// The options as grtc-scene flags without their leading "--"
/// ("objects 10, yaw random, min-spacing 0.06, ..."): what the generated
/// scene's comment records (XML forbids "--" inside a comment).
std::string describeGeneratorOptions(const GeneratorOptions& options);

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
/// one object blocks the straight reach from the start gripper point. Throws
/// InputError when an option is out of range (validateGeneratorOptions) and
/// std::runtime_error when the objects cannot be placed within the draw budget.
SceneSpec generateScene(uint64_t seed, const GeneratorOptions& options);

/// The bundled benchmark's kind: generateScene(seed, GeneratorOptions{K}):
/// yaw 0, centres 0.065 m apart, 5 mm wall margins, the SceneSpec default start.
SceneSpec generateScene(uint64_t seed, int num_objects = 10);

/// The bundled scenes/easy.xml: the goal 0.35 m straight ahead of the start
/// gripper point, three other objects well off its way.
SceneSpec easyScene();

}  // namespace grtc::sim
