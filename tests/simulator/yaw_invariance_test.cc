// A cylinder's yaw is a symmetry: nothing in the physics may change with it
// (issue 12; plane_cylinder.h says what broke and how it is fixed).
#include <fmt/format.h>
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <set>
#include <string>

#include "grtc/sim/plane_cylinder.h"
#include "grtc/sim/world.h"
#include "support/test_scenes.h"

namespace grtc::sim {
namespace {

constexpr double kPi = std::numbers::pi;

double yawOf(int i, int n) { return -kPi + 2.0 * kPi * (i + 0.37) / n; }  // off the axes

/// One cylinder in the middle of the shelf, the robot outside it.
SceneSpec loneCylinder(double yaw) {
  SceneSpec spec;
  spec.model_name = "lone_cylinder";
  spec.objects.push_back(cylinderAt("goal", 1.55, -0.05));
  spec.objects.back().yaw = yaw;
  spec.goal_name = "goal";
  return spec;
}

/// Contacts between the table plane and object `index`'s geom.
int tableContacts(const World& w, int index) {
  const int table = mj_name2id(w.model(), mjOBJ_GEOM, "table");
  const int geom = w.scene().objects()[index].geom_id;
  int n = 0;
  for (int c = 0; c < w.data()->ncon; ++c) {
    const mjContact& con = w.data()->contact[c];
    if ((con.geom1 == table && con.geom2 == geom) || (con.geom2 == table && con.geom1 == geom)) ++n;
  }
  return n;
}

struct RestStats {
  int min_contacts = 1000;
  double max_tilt = 0.0;
  int violations = 0;  ///< steps that ended in an invalid state
};

RestStats restFor(double yaw, double seconds) {
  World w(test::load(loneCylinder(yaw)));
  RestStats s;
  const int steps = static_cast<int>(std::lround(seconds / w.model()->opt.timestep));
  for (int i = 0; i < steps; ++i) {
    s.violations += w.step() != Violation::kNone;
    s.min_contacts = std::min(s.min_contacts, tableContacts(w, 0));
    s.max_tilt = std::max(s.max_tilt, w.objectTilt(0));
  }
  return s;
}

TEST(YawInvariance, LoneCylinderRestsAtEveryYaw) {
  for (int i = 0; i < 48; ++i) {
    const double yaw = yawOf(i, 48);
    const RestStats s = restFor(yaw, 10.0);
    EXPECT_GE(s.min_contacts, 1) << "yaw " << yaw << " lost its table contact";
    EXPECT_LE(s.max_tilt, 0.01) << "yaw " << yaw;
    EXPECT_EQ(s.violations, 0) << "yaw " << yaw;
  }
}

// The cause, kept visible: MuJoCo 2.2.2's own plane-cylinder function drops
// the resting contact at some yaws (skipped on other MuJoCo versions).
TEST(YawInvariance, MujocosOwnPlaneCylinderDropsRestingContacts) {
  if (mj_version() != 222) GTEST_SKIP() << "measured on MuJoCo 2.2.2, this is " << mj_version();
  usePlaneCylinderFunction(PlaneCylinderFunction::kMujoco);
  int dropped = 0;
  for (int i = 0; i < 48; ++i) dropped += restFor(yawOf(i, 48), 10.0).min_contacts == 0;
  usePlaneCylinderFunction(PlaneCylinderFunction::kGrtc);
  EXPECT_GT(dropped, 0);
}

/// Runs `script` (twist, seconds) and returns the final object positions, or
/// the violation's name in `violation`.
std::vector<Pose2> drive(World& w, const std::vector<std::pair<Twist, double>>& script, std::string& violation) {
  violation = "none";
  for (const auto& [twist, seconds] : script) {
    const RolloutResult r = w.applyTwist(twist, seconds);
    if (!r.valid()) {
      violation = std::string(violationName(r.violation));
      break;
    }
  }
  std::vector<Pose2> out;
  for (size_t i = 0; i < w.scene().objects().size(); ++i) out.push_back(w.objectPose(static_cast<int>(i)));
  return out;
}

double maxShiftMm(const std::vector<Pose2>& a, const std::vector<Pose2>& b) {
  double worst = 0.0;
  for (size_t i = 0; i < a.size(); ++i) worst = std::max(worst, 1e3 * std::hypot(a[i].x - b[i].x, a[i].y - b[i].y));
  return worst;
}

TEST(YawInvariance, SamePushEndsAlikeAtEveryYaw) {
  // The goal in the fingers, pushed in hand, then dragged sideways with a turn.
  const std::vector<std::pair<Twist, double>> script = {
      {{0.1, 0.0, 0.0}, 3.0}, {{0.05, 0.03, 0.03}, 1.0}, {{0.0, -0.05, 0.0}, 1.0}};
  SceneSpec spec = test::easyReachSpec(0.2);
  std::string violation;
  World w0(test::load(spec));
  const std::vector<Pose2> at_zero = drive(w0, script, violation);
  ASSERT_EQ(violation, "none");
  ASSERT_GT(at_zero[0].x - spec.objects[0].x, 0.05) << "the push must move the goal";
  for (int i = 0; i < 8; ++i) {
    for (size_t k = 0; k < spec.objects.size(); ++k) spec.objects[k].yaw = yawOf(i + 3 * static_cast<int>(k), 8);
    World w(test::load(spec));
    const std::vector<Pose2> end = drive(w, script, violation);
    EXPECT_EQ(violation, "none") << "yaw set " << i;
    EXPECT_LT(maxShiftMm(end, at_zero), 5.0) << "yaw set " << i;
  }
}

/// The gripper drives a cylinder in hand into three touching others.
SceneSpec clusterSpec() {
  SceneSpec spec;
  spec.model_name = "cluster_push";
  const Pose2 g = gripperPoseForBase(spec.robot_base);
  const double x0 = g.x + 0.25, y0 = g.y;
  spec.objects.push_back(cylinderAt("goal", x0, y0));
  spec.objects.push_back(cylinderAt("a", x0 + 0.060, y0 + 0.004));  // touching the goal
  spec.objects.push_back(cylinderAt("b", x0 + 0.1125, y0 - 0.026));  // touching a
  spec.objects.push_back(cylinderAt("c", x0 + 0.1125, y0 + 0.034));  // touching a and b
  spec.goal_name = "goal";
  return spec;
}

std::set<int> tippedDuring(World& w, const std::vector<std::pair<Twist, double>>& script) {
  std::set<int> tipped;
  const double dt = w.model()->opt.timestep;
  for (const auto& [twist, seconds] : script) {
    const int steps = static_cast<int>(std::lround(seconds / dt));
    for (int s = 0; s < steps; ++s) {
      const RolloutResult r = w.applyTwist(twist, dt);
      for (size_t i = 0; i < w.scene().objects().size(); ++i)
        if (w.objectTilt(static_cast<int>(i)) > w.limits().tip_limit_rad) tipped.insert(static_cast<int>(i));
      if (r.violation != Violation::kNone && r.violation != Violation::kObjectTipped) return tipped;
    }
  }
  return tipped;
}

TEST(YawInvariance, ClusterPushTipsNothingNewAtAnyYaw) {
  const std::vector<std::pair<Twist, double>> script = {{{0.1, 0.0, 0.0}, 2.5}, {{0.06, 0.03, -0.03}, 1.0}};
  SceneSpec spec = clusterSpec();
  ValidityLimits limits;
  World w0(test::load(spec), limits);
  const std::set<int> at_zero = tippedDuring(w0, script);
  const Pose2 moved = w0.objectPose(3);
  ASSERT_GT(std::hypot(moved.x - spec.objects[3].x, moved.y - spec.objects[3].y), 0.01)
      << "the push must reach the far end of the cluster";
  for (int i = 0; i < 8; ++i) {
    for (size_t k = 0; k < spec.objects.size(); ++k) spec.objects[k].yaw = yawOf(5 * i + 2 * static_cast<int>(k), 40);
    World w(test::load(spec), limits);
    const std::set<int> tipped = tippedDuring(w, script);
    for (int t : tipped) EXPECT_TRUE(at_zero.count(t)) << "yaw set " << i << " tips " << spec.objects[t].name;
  }
}

constexpr double kStopHeightM = 0.003;

/// Horizontal force (N, along +x, at the centre of mass: mid height) at which
/// a cylinder held by a low stop starts to tip, found by a slow ramp.
double tipForce(double yaw) {
  SceneSpec spec = loneCylinder(yaw);
  const ObjectSpec& o = spec.objects[0];
  std::string xml = toMjcf(spec);
  // A 3 mm high stop touching the cylinder's +x side: it cannot slide, and
  // it pivots about its bottom rim (the stop's push-back acts at most 3 mm up).
  const std::string stop = fmt::format(
      "    <geom name=\"stop\" class=\"shelf\" pos=\"{} {} {}\" size=\"0.01 0.05 {}\"/>\n",
      o.x + o.radius_m + 0.01, o.y, ShelfDims::kTableTopZ + 0.5 * kStopHeightM, 0.5 * kStopHeightM);
  xml.insert(xml.find("    <body name=\"robot\""), stop);
  World w(Scene::loadString(xml, "tip_force"));
  const int body = w.scene().objects()[0].body_id;
  const double dt = w.model()->opt.timestep;
  for (int i = 0; i < 125; ++i) w.step();  // settle
  const double ramp_n_per_s = 10.0;
  for (int i = 1; i < 2000; ++i) {
    const double force = ramp_n_per_s * i * dt;
    w.data()->xfrc_applied[6 * body] = force;
    w.step();
    if (w.objectTilt(0) > 0.02) return force;
  }
  return 1e9;
}

TEST(YawInvariance, TipForceIsTheSameAtEveryYawAndMatchesTheDisc) {
  const double full_disc = 10.0 * 9.81 * 0.03 / 0.05;  // m g r / h: 58.9 N
  double lo = 1e9, hi = 0.0;
  for (int i = 0; i < 8; ++i) {
    const double f = tipForce(yawOf(i, 8));
    lo = std::min(lo, f);
    hi = std::max(hi, f);
    EXPECT_NEAR(f, full_disc, 0.15 * full_disc) << "yaw " << yawOf(i, 8);
  }
  EXPECT_LE(hi, 1.15 * lo) << "tip force from " << lo << " to " << hi << " N over yaws";
}

}  // namespace
}  // namespace grtc::sim
