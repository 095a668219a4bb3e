#include "grtc/sim/scene_generator.h"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <random>
#include <stdexcept>

#include "grtc/common/errors.h"

namespace grtc::sim {
namespace {

using S = ShelfDims;
using G = GeneratorRules;

// Draws after which a partly built scene is abandoned and restarted: a random
// early layout can leave no room for the last objects.
constexpr int kDrawsPerObjectBeforeRestart = 200;

/// Uniform doubles from the raw generator output, identical on every platform.
class UniformSource {
 public:
  explicit UniformSource(uint64_t seed) : engine_(seed) {}
  /// In [lo, hi): the top 53 bits of one draw, scaled.
  double uniform(double lo, double hi) {
    const double unit = static_cast<double>(engine_() >> 11) * 0x1.0p-53;
    return lo + (hi - lo) * unit;
  }

 private:
  std::mt19937_64 engine_;
};

// Coordinates on a 0.1 mm grid: the MJCF text then holds exactly the numbers
// the spacing and blocking checks saw, so a reloaded scene agrees with them.
double onGrid(double v) { return std::round(v * 1e4) / 1e4; }

// Yaws on a 1e-6 rad grid: toMjcf prints them with six decimals.
double yawOnGrid(double v) { return std::round(v * 1e6) / 1e6; }

constexpr double kPi = 3.14159265358979323846;

struct Range {
  double lo, hi;
};

struct Placement {
  Range goal_x, others_x, y;
};

// The goal's largest x: the paper's 1.76, or the back wall limit for its
// margin, whichever is smaller.
double goalXMax(double radius_m, double goal_wall_margin_m) {
  return std::min(G::kGoalXMax, S::kInteriorXMax - radius_m - goal_wall_margin_m);
}

Placement placementFor(double radius_m, const GeneratorOptions& opt) {
  const double inset = radius_m + G::kWallMarginM;
  const double x_cap = S::kInteriorXMax - inset;
  return {{opt.goal_x_min_m, goalXMax(radius_m, opt.goal_wall_margin_m)},
          {std::max(G::kOthersXMin, S::kInteriorXMin + inset), std::min(G::kOthersXMax, x_cap)},
          {S::kInteriorYMin + inset, S::kInteriorYMax - inset}};
}

ObjectSpec objectAt(int index, double x, double y) {
  return cylinderAt(fmt::format("obj_{}", index), x, y);
}

bool clearOfAll(const std::vector<ObjectSpec>& placed, double x, double y, double min_spacing_m) {
  return std::all_of(placed.begin(), placed.end(), [&](const ObjectSpec& o) {
    return std::hypot(o.x - x, o.y - y) >= min_spacing_m;
  });
}

const char* yawName(YawMode m) { return m == YawMode::kRandom ? "random" : "zero"; }
const char* startName(RobotStart s) { return s == RobotStart::kOriginal ? "original" : "outside"; }

}  // namespace

Pose2 robotStartPose(RobotStart start) {
  return start == RobotStart::kOriginal ? Pose2{0.0, 0.0, 0.0} : SceneSpec{}.robot_base;
}

GeneratorOptions GeneratorOptions::realistic(int num_objects) {
  GeneratorOptions o;
  o.num_objects = num_objects;
  o.yaw = YawMode::kRandom;
  o.min_spacing_m = kMinSpacingLowerM;
  o.goal_wall_margin_m = 0.002;
  o.robot_start = RobotStart::kOriginal;
  return o;
}

void validateGeneratorOptions(const GeneratorOptions& o) {
  using O = GeneratorOptions;
  if (o.num_objects < G::kMinObjects || o.num_objects > G::kMaxObjects)
    throw InputError(fmt::format("number of objects {} is outside [{}, {}]", o.num_objects, G::kMinObjects,
                                 G::kMaxObjects));
  // Written so that NaN fails too.
  if (!(o.min_spacing_m >= O::kMinSpacingLowerM && o.min_spacing_m <= O::kMinSpacingUpperM))
    throw InputError(fmt::format("min-spacing {} m is outside [{}, {}] m", o.min_spacing_m, O::kMinSpacingLowerM,
                                 O::kMinSpacingUpperM));
  if (!(o.goal_wall_margin_m >= 0.0 && o.goal_wall_margin_m <= O::kMarginUpperM))
    throw InputError(fmt::format("goal-wall-margin {} m is outside [0, {}] m", o.goal_wall_margin_m,
                                 O::kMarginUpperM));
  const double x_max = goalXMax(S::kCylinderRadius, o.goal_wall_margin_m);
  if (!(o.goal_x_min_m >= G::kOthersXMin && o.goal_x_min_m <= x_max))
    throw InputError(fmt::format("goal-x-min {} m is outside [{}, {}] m (the largest goal x for goal-wall-margin {})",
                                 o.goal_x_min_m, G::kOthersXMin, x_max, o.goal_wall_margin_m));
  if (o.yaw != YawMode::kZero && o.yaw != YawMode::kRandom)
    throw InputError(fmt::format("yaw mode {} is not zero or random", static_cast<int>(o.yaw)));
  if (o.robot_start != RobotStart::kOutside && o.robot_start != RobotStart::kOriginal)
    throw InputError(fmt::format("robot-start {} is not outside or original", static_cast<int>(o.robot_start)));
}

std::string describeGeneratorOptions(const GeneratorOptions& o) {
  return fmt::format("objects {}, yaw {}, min-spacing {}, goal-wall-margin {}, goal-x-min {}, robot-start {}",
                     o.num_objects, yawName(o.yaw), o.min_spacing_m, o.goal_wall_margin_m, o.goal_x_min_m,
                     startName(o.robot_start));
}

ReachCorridor::ReachCorridor(double start_x, double start_y, double goal_x, double goal_y)
    : sx_(start_x),
      sy_(start_y),
      dx_(goal_x - start_x),
      dy_(goal_y - start_y),
      length2_(dx_ * dx_ + dy_ * dy_) {}

bool ReachCorridor::blocks(double x, double y, double radius_m) const {
  const double along = length2_ > 0 ? ((x - sx_) * dx_ + (y - sy_) * dy_) / length2_ : 0.0;
  if (along >= 1.0) return false;  // at or beyond the goal centre: not in the way
  const double t = std::max(along, 0.0);
  const double dist = std::hypot(x - (sx_ + t * dx_), y - (sy_ + t * dy_));
  return dist < kFingerOuterHalfSpanM + radius_m;
}

ReachCorridor reachCorridor(const SceneSpec& spec) {
  const auto goal = std::find_if(spec.objects.begin(), spec.objects.end(),
                                 [&](const ObjectSpec& o) { return o.name == spec.goal_name; });
  if (goal == spec.objects.end())
    throw InputError(fmt::format("scene spec '{}': goal '{}' is not one of its objects",
                                 spec.model_name, spec.goal_name));
  const Pose2 start = gripperPoseForBase(spec.robot_base);
  return ReachCorridor(start.x, start.y, goal->x, goal->y);
}

std::vector<std::string> corridorBlockers(const SceneSpec& spec) {
  const ReachCorridor corridor = reachCorridor(spec);
  std::vector<std::string> names;
  for (const ObjectSpec& o : spec.objects) {
    if (o.name == spec.goal_name) continue;
    const double r = o.shape == ObjectShape::kCylinder ? o.radius_m : std::hypot(o.half_x_m, o.half_y_m);
    if (corridor.blocks(o.x, o.y, r)) names.push_back(o.name);
  }
  return names;
}

SceneSpec generateScene(uint64_t seed, int num_objects) {
  GeneratorOptions options;
  options.num_objects = num_objects;
  return generateScene(seed, options);
}

SceneSpec generateScene(uint64_t seed, const GeneratorOptions& opt) {
  validateGeneratorOptions(opt);
  const int num_objects = opt.num_objects;
  SceneSpec spec;
  spec.model_name = fmt::format("grtc_seed_{}", seed);
  spec.goal_name = "obj_0";
  spec.robot_base = robotStartPose(opt.robot_start);
  // No "--" here: XML forbids a double hyphen inside a comment, and toMjcf
  // writes this as one. The command is `grtc-scene generate --seed N --objects K`
  // plus, unless the options are the bundled benchmark's, one flag per option.
  spec.comment = fmt::format("generated by grtc-scene generate with seed {} and {} objects", seed, num_objects);
  GeneratorOptions bench;
  bench.num_objects = num_objects;
  if (!(opt == bench))
    spec.comment += fmt::format(" with the options {} (each a grtc-scene generate flag and its value)", describeGeneratorOptions(opt));
  const Placement where = placementFor(S::kCylinderRadius, opt);
  UniformSource rng(seed);
  // The yaw of an object is drawn right after its place is accepted, so with
  // yaw zero the stream (and the scene) is exactly the one without yaws.
  auto drawYaw = [&](ObjectSpec& o) {
    if (opt.yaw == YawMode::kRandom) o.yaw = yawOnGrid(rng.uniform(-kPi, kPi));
  };

  int draws = 0, restarts = 0;
  std::string last_failure = "none";
  while (draws < G::kMaxDraws) {
    spec.objects.clear();
    spec.objects.push_back(objectAt(0, onGrid(rng.uniform(where.goal_x.lo, where.goal_x.hi)),
                                      onGrid(rng.uniform(where.y.lo, where.y.hi))));
    drawYaw(spec.objects.back());
    ++draws;
    bool stuck = false;
    for (int k = 1; k < num_objects && !stuck; ++k) {
      bool placed = false;
      for (int tries = 0; tries < kDrawsPerObjectBeforeRestart && draws < G::kMaxDraws; ++tries) {
        ++draws;
        const double x = onGrid(rng.uniform(where.others_x.lo, where.others_x.hi));
        const double y = onGrid(rng.uniform(where.y.lo, where.y.hi));
        if (!clearOfAll(spec.objects, x, y, opt.min_spacing_m)) continue;
        spec.objects.push_back(objectAt(k, x, y));
        drawYaw(spec.objects.back());
        placed = true;
        break;
      }
      if (!placed) {
        stuck = true;
        last_failure = fmt::format("no free place for obj_{}", k);
      }
    }
    if (stuck) {
      ++restarts;
      continue;
    }
    if (num_objects == 1 || !corridorBlockers(spec).empty()) return spec;
    ++restarts;
    last_failure = "no object blocked the straight reach";
  }
  throw std::runtime_error(fmt::format(
      "generateScene(seed {}, {}): gave up after {} position draws and {} restarts "
      "(last failure: {})",
      seed, describeGeneratorOptions(opt), draws, restarts, last_failure));
}

SceneSpec easyScene() {
  SceneSpec spec;
  spec.model_name = "grtc_easy";
  spec.comment = "generated by grtc-scene generate with the easy option";
  spec.goal_name = "obj_0";
  const Pose2 start = gripperPoseForBase(spec.robot_base);
  spec.objects = {objectAt(0, onGrid(start.x + 0.35), onGrid(start.y)),
                  objectAt(1, 1.30, 0.17), objectAt(2, 1.62, 0.16), objectAt(3, 1.56, -0.27)};
  return spec;
}

}  // namespace grtc::sim
