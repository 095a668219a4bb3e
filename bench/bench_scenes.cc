#include "bench_scenes.h"

#include <fmt/format.h>

#include <cmath>
#include <limits>

namespace grtc::bench {
using sim::cylinderAt;

sim::SceneSpec clutterSpec() {
  sim::SceneSpec spec;
  spec.model_name = "bench_clutter10";
  spec.comment = "grtc-bench physics: built-in 10-object scene";
  // Centre distances are at least 0.094 m, so the objects start apart.
  const double xy[10][2] = {{1.71, -0.05}, {1.46, -0.04}, {1.47, 0.06},  {1.50, -0.15},
                            {1.56, 0.01},  {1.60, -0.09}, {1.62, 0.12},  {1.66, 0.03},
                            {1.72, -0.17}, {1.74, 0.12}};
  for (int i = 0; i < 10; ++i)
    spec.objects.push_back(cylinderAt(i == 0 ? "goal" : "obj" + std::to_string(i), xy[i][0], xy[i][1]));
  spec.goal_name = "goal";
  // The gripper line (y = -0.047) runs through obj1, obj4 and the goal.
  spec.robot_base = sim::basePoseForGripper({1.30, -0.047, 0.0});
  return spec;
}

std::vector<TimedTwist> clutterScript() {
  // About 0.3 m forward at most: deep enough to push three objects into
  // others, short of crushing them against the back wall.
  return {{{0.1, 0.0, 0.0}, 1.0},    {{0.08, 0.02, 0.0}, 1.0},  {{0.05, -0.04, 0.04}, 1.0},
          {{0.03, 0.04, -0.04}, 1.0}, {{-0.05, 0.0, 0.0}, 1.0},  {{0.05, -0.02, 0.02}, 1.0},
          {{-0.1, 0.0, 0.0}, 1.0},    {{-0.1, 0.0, -0.02}, 1.0}};
}

namespace {

sim::SceneSpec pushSpec(const std::string& name, double gx, double gy, double gyaw) {
  sim::SceneSpec spec;
  spec.model_name = "bench_" + name;
  spec.comment = "grtc-bench physics: push case " + name;
  spec.goal_name = "goal";
  spec.robot_base = sim::basePoseForGripper({gx, gy, gyaw});
  return spec;
}

// One cylinder 1 cm ahead of the fingertips (0.059 ahead of G), `lateral_m`
// to the left of G, driven into at `speed` then with a drift and a turn.
PushCase glance(const std::string& name, double lateral_m, double speed) {
  const double gx = 1.368, gy = -0.047;
  PushCase c{name, pushSpec(name, gx, gy, 0.0), {}};
  c.spec.objects.push_back(cylinderAt("goal", gx + 0.059 + 0.03 + 0.01, gy + lateral_m));
  c.script = {{{speed, 0.0, 0.0}, 1.0}, {{0.9 * speed, 0.015, 0.03}, 1.0}};
  return c;
}

}  // namespace

std::vector<PushCase> singlePushCases() {
  std::vector<PushCase> cases;
  {
    // facts.md q_a1: G 0.055 behind the object; it slides into the gap, meets
    // the palm after 7 cm and is pushed and turned with the gripper.
    PushCase c{"in_hand", pushSpec("in_hand", 1.40, -0.047, 0.0), {}};
    c.spec.objects.push_back(cylinderAt("goal", 1.40 + 0.055, -0.047));
    c.script = {{{0.1, 0.0, 0.0}, 1.0}, {{0.06, 0.03, 0.05}, 1.0}};
    cases.push_back(c);
  }
  {
    // facts.md q_a2: the object 0.12 m to the gripper's right, pushed along
    // -y by the outer face of the right finger and the palm side.
    PushCase c{"side", pushSpec("side", 1.45, 0.0, 0.0), {}};
    c.spec.objects.push_back(cylinderAt("goal", 1.45, -0.12));
    // Turning clockwise adds to the push: the gripper is 1.27 m ahead of the
    // yaw axis.
    c.script = {{{0.0, -0.07, 0.0}, 1.0}, {{0.01, -0.05, -0.03}, 1.0}};
    cases.push_back(c);
  }
  return cases;
}

std::vector<PushCase> glanceFamily() {
  // The left finger's inner face is at +0.039, its outer face at +0.051: from
  // 0.015 the object is hit by the fingertip's inner edge and pulled into
  // the gap, past 0.045 by its outer edge and deflected outwards.
  std::vector<PushCase> cases;
  for (double lateral : {0.015, 0.02, 0.025, 0.03, 0.035, 0.04, 0.045, 0.05, 0.055, 0.06})
    for (double speed : {0.05, 0.08, 0.1})
      cases.push_back(glance(fmt::format("glance_{:.3f}_{:.2f}", lateral, speed), lateral, speed));
  return cases;
}

PushCase clusterPushCase() {
  const double gx = 1.40, gy = -0.047;
  PushCase c{"cluster", pushSpec("cluster", gx, gy, 0.0), {}};
  // The pushed object sits between the fingers, 1.5 cm from the palm face;
  // the cluster starts 2 cm ahead of it. 0.0605 m centre spacing: touching
  // within half a millimetre, not overlapping.
  const double s = 0.0605, c60 = 0.5 * s, s60 = std::sqrt(3.0) / 2.0 * s;
  const double ax = gx + 0.08;
  c.spec.objects.push_back(cylinderAt("goal", gx, gy));
  c.spec.objects.push_back(cylinderAt("c1", ax, gy));
  c.spec.objects.push_back(cylinderAt("c2", ax + s60, gy + c60));
  c.spec.objects.push_back(cylinderAt("c3", ax + s60, gy - c60));
  c.spec.objects.push_back(cylinderAt("c4", ax + 2 * s60, gy));
  // Forward, then with a slight drift and turn, so contacts change direction.
  c.script = {{{0.08, 0.0, 0.0}, 1.0}, {{0.07, 0.015, 0.03}, 1.0}};
  return c;
}

double scriptDuration(const std::vector<TimedTwist>& script) {
  double t = 0.0;
  for (const auto& s : script) t += s.duration_s;
  return t;
}

void placeNearClutter(sim::World& world) {
  const sim::Scene& scene = world.scene();
  const Pose2 g = world.gripperPose();
  const double c = std::cos(g.yaw), s = std::sin(g.yaw);
  // Objects in the band swept by the fingers (outer faces about 5 cm out).
  double advance = std::numeric_limits<double>::infinity();
  for (int i = 0; i < static_cast<int>(scene.objects().size()); ++i) {
    const Pose2 o = world.objectPose(i);
    const double along = c * (o.x - g.x) + s * (o.y - g.y);
    const double across = -s * (o.x - g.x) + c * (o.y - g.y);
    const double r = scene.objects()[i].footprint_radius_m;
    if (std::abs(across) > r + 0.05 || along <= 0.0) continue;
    advance = std::min(advance, along - r - scene.gripper().tip_x_m - 0.01);
  }
  if (!std::isfinite(advance) || advance <= 0.0) return;
  const sim::Snapshot before = world.snapshot();
  mjtNum* q = world.data()->qpos + scene.robotQposAdr();
  q[0] += c * advance;
  q[1] += s * advance;
  if (world.checkState() != sim::Violation::kNone) world.restore(before);
  world.checkState();  // refresh derived quantities for the restored state
}

}  // namespace grtc::bench
