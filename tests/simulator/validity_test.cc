// Each validity rule fires, under its stable name; the goal predicate holds
// exactly when the goal lies between the fingers and between palm and tips.
#include <gtest/gtest.h>

#include <cmath>

#include "grtc/sim/world.h"
#include "support/test_scenes.h"

namespace grtc::sim {
namespace {

// Snapshot layout (world.h): time, qpos, ... so qpos[i] is at 1 + i.
constexpr int kQposInSnapshot = 1;

/// Moves object `index` to (x, y) on the table, tilted by `tilt_rad` about
/// the world x axis, by restoring an edited snapshot; zero velocity.
void placeObject(World& w, int index, double x, double y, double tilt_rad = 0.0) {
  Snapshot s = w.snapshot();
  const MovableObject& o = w.scene().objects()[index];
  mjtNum* q = s.data() + kQposInSnapshot + o.qpos_adr;
  q[0] = x;
  q[1] = y;
  // Quaternion (w, x, y, z) of a rotation by tilt_rad about x.
  q[3] = std::cos(0.5 * tilt_rad);
  q[4] = std::sin(0.5 * tilt_rad);
  q[5] = 0.0;
  q[6] = 0.0;
  w.restore(s);
}

/// Puts the robot base at a world pose by editing qpos directly.
void placeRobot(World& w, const Pose2& base) {
  mjtNum* q = w.data()->qpos + w.scene().robotQposAdr();
  q[0] = base.x - w.scene().robotBodyX();
  q[1] = base.y - w.scene().robotBodyY();
  q[2] = base.yaw;
  mj_forward(w.model(), w.data());
}

/// World position of a point given in the gripper frame.
Pose2 inGripperFrame(const World& w, double depth_m, double lateral_m) {
  const Pose2 g = w.gripperPose();
  const double c = std::cos(g.yaw), s = std::sin(g.yaw);
  return {g.x + c * depth_m - s * lateral_m, g.y + s * depth_m + c * lateral_m, g.yaw};
}

// easyReachSpec(0.35): the goal 0.35 m ahead of the gripper, which starts
// outside the shelf; nothing lies between the gripper and the left wall.
World makeWorld() { return World(test::load(test::easyReachSpec(0.35))); }

TEST(Validity, NamesAreStable) {
  EXPECT_EQ(violationName(Violation::kNone), "none");
  EXPECT_EQ(violationName(Violation::kRobotTouchesShelf), "robot_touches_shelf");
  EXPECT_EQ(violationName(Violation::kObjectLeftShelf), "object_left_shelf");
  EXPECT_EQ(violationName(Violation::kObjectTipped), "object_tipped");
  EXPECT_EQ(violationName(Violation::kPhysicsUnstable), "physics_unstable");
  EXPECT_EQ(violationName(Violation::kRobotNearShelf), "robot_near_shelf");
}

TEST(Validity, ValidMotionIsNone) {
  World w = makeWorld();
  EXPECT_EQ(w.checkState(), Violation::kNone);
  const RolloutResult r = w.applyTwist({0.1, 0.0, 0.0}, 1.0);
  EXPECT_EQ(r.violation, Violation::kNone) << violationName(r.violation);
  EXPECT_EQ(r.steps, static_cast<int>(std::lround(1.0 / w.model()->opt.timestep)));
  EXPECT_EQ(w.checkState(), Violation::kNone);
}

TEST(Validity, RobotDrivenIntoSideWallTouchesShelf) {
  World w = makeWorld();
  // Into the shelf (fingertips stop short of the goal), then left into the wall.
  ASSERT_TRUE(w.applyTwist({0.1, 0.0, 0.0}, 2.5).valid());
  const double left_finger_y = w.gripperPose().y + w.scene().gripper().inner_half_gap_m;
  const double to_wall_m = w.scene().shelf().y_max - left_finger_y;
  const double planned_s = 2.0 * to_wall_m / 0.1;  // twice the time needed
  const RolloutResult r = w.applyTwist({0.0, 0.1, 0.0}, planned_s);
  EXPECT_EQ(r.violation, Violation::kRobotTouchesShelf);
  EXPECT_EQ(violationName(r.violation), "robot_touches_shelf");
  // The rollout stopped at the wall, not at the end of the twist.
  EXPECT_LT(r.steps, std::lround(planned_s / w.model()->opt.timestep));
  EXPECT_EQ(w.checkState(), Violation::kRobotTouchesShelf);
}

TEST(Validity, NoRobotShelfContactGoesUnreported) {
  // Step by step towards the wall: every state a rollout calls valid must also
  // pass checkState(), including the last one of the rollout.
  World w = makeWorld();
  ASSERT_TRUE(w.applyTwist({0.1, 0.0, 0.0}, 2.5).valid());
  const double dt = w.model()->opt.timestep;
  for (int i = 0; i < 1000; ++i) {
    const RolloutResult r = w.applyTwist({0.0, 0.1, 0.0}, dt);
    const Violation now = w.checkState();
    if (!r.valid()) {
      EXPECT_EQ(r.violation, Violation::kRobotTouchesShelf);
      return;
    }
    ASSERT_EQ(now, Violation::kNone) << "rollout " << i << " ended touching the shelf but was valid";
  }
  FAIL() << "never reached the wall";
}

TEST(Validity, CheckingAStateDoesNotChangeWhatFollows) {
  // A validity check must not perturb the simulation (mj_forward rewrites the
  // solver warm start), or planning and replay would drift apart.
  World w(test::load(test::easyReachSpec(0.2)));
  ASSERT_TRUE(w.applyTwist({0.1, 0.0, 0.0}, 2.0).valid());  // the goal is in contact
  const Snapshot start = w.snapshot();
  ASSERT_TRUE(w.applyTwist({0.08, 0.02, 0.01}, 1.0).valid());
  const Snapshot unchecked = w.snapshot();
  w.restore(start);
  ASSERT_EQ(w.checkState(), Violation::kNone);
  ASSERT_EQ(w.checkState(), Violation::kNone);
  EXPECT_EQ(w.snapshot(), start);
  ASSERT_TRUE(w.applyTwist({0.08, 0.02, 0.01}, 1.0).valid());
  EXPECT_EQ(w.snapshot(), unchecked);
}

TEST(Validity, ObjectOutsideShelfLeftShelf) {
  World w = makeWorld();
  const ShelfInterior& shelf = w.scene().shelf();
  const int goal = w.scene().goalIndex();
  const double r = w.scene().goal().footprint_radius_m;
  const double tol = w.limits().shelf_tolerance_m;
  // Footprint over the open front edge, beyond the contact tolerance.
  placeObject(w, goal, shelf.x_min + r - tol - 3e-3, -0.05);
  EXPECT_EQ(w.checkState(), Violation::kObjectLeftShelf);
  EXPECT_EQ(violationName(w.checkState()), "object_left_shelf");
  // Within the tolerance (the penetration contacts allow) it is still inside.
  placeObject(w, goal, shelf.x_min + r - 0.5 * tol, -0.05);
  EXPECT_EQ(w.checkState(), Violation::kNone);
  // Fully out in front of the shelf: the next step reports it too.
  placeObject(w, goal, shelf.x_min - 0.1, -0.05);
  EXPECT_EQ(w.checkState(), Violation::kObjectLeftShelf);
  EXPECT_EQ(w.step(), Violation::kObjectLeftShelf);
}

TEST(Validity, TiltedObjectTipped) {
  World w = makeWorld();
  const int goal = w.scene().goalIndex();
  const Pose2 p = w.objectPose(goal);
  placeObject(w, goal, p.x, p.y, 0.15);
  EXPECT_NEAR(w.objectTilt(goal), 0.15, 1e-9);
  EXPECT_EQ(w.checkState(), Violation::kObjectTipped);
  EXPECT_EQ(violationName(w.checkState()), "object_tipped");
  placeObject(w, goal, p.x, p.y, 0.05);
  EXPECT_NEAR(w.objectTilt(goal), 0.05, 1e-9);
  EXPECT_EQ(w.checkState(), Violation::kNone);
}

// Puts the gripper inside the shelf, turned a little so that the gripper
// frame is not the world frame.
void moveGripperIntoShelf(World& w) {
  const Pose2 b = w.robotPose();
  placeRobot(w, {b.x + 0.3, b.y, 0.2});
}

TEST(Grasp, GeometryMatchesTheModel) {
  World w = makeWorld();
  const GripperGeometry& g = w.scene().gripper();
  // facts.md: gap about 0.0785, fingertips 0.059 beyond the reference point.
  EXPECT_NEAR(2.0 * g.inner_half_gap_m, 0.0785, 1e-6);
  EXPECT_NEAR(g.tip_x_m, 0.059, 1e-6);
  EXPECT_LT(g.palm_x_m, -w.scene().goal().footprint_radius_m);
}

TEST(Grasp, CentredBetweenFingersIsReached) {
  World w = makeWorld();
  moveGripperIntoShelf(w);
  const Pose2 at = inGripperFrame(w, 0.0, 0.0);
  placeObject(w, w.scene().goalIndex(), at.x, at.y);
  const GraspStatus st = w.graspStatus();
  EXPECT_NEAR(st.depth_m, 0.0, 1e-9);
  EXPECT_NEAR(st.lateral_m, 0.0, 1e-9);
  EXPECT_TRUE(st.laterally_inside);
  EXPECT_TRUE(st.depth_inside);
  EXPECT_TRUE(st.reached());
  EXPECT_TRUE(w.goalReached());
}

TEST(Grasp, LateralOffsetIsNotReached) {
  World w = makeWorld();
  moveGripperIntoShelf(w);
  for (double lateral : {0.02, -0.02}) {
    const Pose2 at = inGripperFrame(w, 0.0, lateral);
    placeObject(w, w.scene().goalIndex(), at.x, at.y);
    const GraspStatus st = w.graspStatus();
    EXPECT_NEAR(st.lateral_m, lateral, 1e-9);
    EXPECT_FALSE(st.laterally_inside) << lateral;
    EXPECT_TRUE(st.depth_inside) << lateral;
    EXPECT_FALSE(st.reached()) << lateral;
  }
}

TEST(Grasp, TooDeepIsNotReached) {
  World w = makeWorld();
  moveGripperIntoShelf(w);
  // Centre on the palm face: half the object would be inside the palm.
  const Pose2 at = inGripperFrame(w, w.scene().gripper().palm_x_m, 0.0);
  placeObject(w, w.scene().goalIndex(), at.x, at.y);
  const GraspStatus st = w.graspStatus();
  EXPECT_TRUE(st.laterally_inside);
  EXPECT_FALSE(st.depth_inside);
  EXPECT_FALSE(st.reached());
}

TEST(Grasp, TooShallowIsNotReached) {
  World w = makeWorld();
  moveGripperIntoShelf(w);
  // Centre at the fingertips: half the object sticks out of the gripper.
  const Pose2 at = inGripperFrame(w, w.scene().gripper().tip_x_m, 0.0);
  placeObject(w, w.scene().goalIndex(), at.x, at.y);
  const GraspStatus st = w.graspStatus();
  EXPECT_TRUE(st.laterally_inside);
  EXPECT_FALSE(st.depth_inside);
  EXPECT_FALSE(st.reached());
}

/// Gap between the left finger's outer face and the left wall's inner face
/// (the robot at yaw 0: both boxes axis-aligned).
double leftFingerToWall(const World& w) {
  const mjModel* m = w.model();
  const int finger = mj_name2id(m, mjOBJ_GEOM, "finger_left");
  const int wall = mj_name2id(m, mjOBJ_GEOM, "wall_left");
  const mjData* d = w.data();
  return (d->geom_xpos[3 * wall + 1] - m->geom_size[3 * wall + 1]) -
         (d->geom_xpos[3 * finger + 1] + m->geom_size[3 * finger + 1]);
}

TEST(Clearance, StopsTheRobotThatFarFromTheWallAndChangesNoPhysics) {
  World plain = makeWorld();
  ValidityLimits limits;
  limits.shelf_clearance_m = 0.01;
  World margined(plain.scenePtr(), limits);
  ASSERT_TRUE(plain.applyTwist({0.1, 0.0, 0.0}, 2.5).valid());
  ASSERT_TRUE(margined.applyTwist({0.1, 0.0, 0.0}, 2.5).valid());
  ASSERT_GT(leftFingerToWall(margined), 0.02);
  // Towards the left wall in 1 ms rollouts: the margined world refuses the
  // first state within 1 cm; until then both worlds are bit-identical.
  const double dt = plain.model()->opt.timestep;
  for (int i = 0; i < 3000; ++i) {
    const RolloutResult r = margined.applyTwist({0.0, 0.1, 0.0}, dt);
    ASSERT_TRUE(plain.applyTwist({0.0, 0.1, 0.0}, dt).valid()) << "the plain world touched the wall first";
    if (!r.valid()) {
      EXPECT_EQ(r.violation, Violation::kRobotNearShelf);
      EXPECT_EQ(margined.checkState(), Violation::kRobotNearShelf);
      EXPECT_EQ(plain.checkState(), Violation::kNone);
      const double gap = leftFingerToWall(margined);
      EXPECT_LT(gap, 0.01);
      EXPECT_GT(gap, 0.0095);  // one 0.1 mm step of motion past the margin at most
      return;
    }
    ASSERT_EQ(margined.snapshot(), plain.snapshot()) << "step " << i;
  }
  FAIL() << "never came near the wall";
}

TEST(Clearance, ZeroMeansTouchingOnly) {
  World w = makeWorld();
  ASSERT_TRUE(w.applyTwist({0.1, 0.0, 0.0}, 2.5).valid());
  // About 2 mm from the wall: valid without a clearance; with one, the rule
  // holds for a clearance 0.5 mm short of the gap and fails 0.5 mm past it.
  const RolloutResult r = w.applyTwist({0.0, 0.1, 0.0}, (leftFingerToWall(w) - 0.002) / 0.1);
  ASSERT_TRUE(r.valid()) << violationName(r.violation);
  EXPECT_EQ(w.checkState(), Violation::kNone);
  const double gap = leftFingerToWall(w);
  ASSERT_GT(gap, 0.001);
  ASSERT_LT(gap, 0.004);
  ValidityLimits limits;
  limits.shelf_clearance_m = gap - 0.0005;
  w.setLimits(limits);
  EXPECT_EQ(w.checkState(), Violation::kNone);
  limits.shelf_clearance_m = gap + 0.0005;
  w.setLimits(limits);
  EXPECT_EQ(w.checkState(), Violation::kRobotNearShelf);
}

TEST(Grasp, MarginsShrinkTheWindow) {
  World w = makeWorld();
  moveGripperIntoShelf(w);
  const GripperGeometry& g = w.scene().gripper();
  const double r = w.scene().goal().footprint_radius_m;
  GraspTolerance margined;
  margined.depth_margin_m = 0.008;
  margined.lateral_margin_m = 0.004;
  // 5 mm inside the fingertips: grasped, but not with an 8 mm depth margin.
  Pose2 at = inGripperFrame(w, g.tip_x_m - r - 0.005, 0.0);
  placeObject(w, w.scene().goalIndex(), at.x, at.y);
  EXPECT_TRUE(w.graspStatus().reached());
  EXPECT_FALSE(w.graspStatus(margined).depth_inside);
  // 10 mm inside: both.
  at = inGripperFrame(w, g.tip_x_m - r - 0.010, 0.0);
  placeObject(w, w.scene().goalIndex(), at.x, at.y);
  EXPECT_TRUE(w.graspStatus(margined).reached());
  // Laterally 1 mm from a finger: grasped (2 mm of play), not with a 4 mm
  // lateral margin (2 mm from the finger at least).
  const double lateral = g.inner_half_gap_m - r - 0.001;
  at = inGripperFrame(w, sim::graspDepthTarget(w.scene()), lateral);
  placeObject(w, w.scene().goalIndex(), at.x, at.y);
  EXPECT_TRUE(w.graspStatus().reached());
  EXPECT_TRUE(w.graspStatus(margined).depth_inside);
  EXPECT_FALSE(w.graspStatus(margined).laterally_inside);
}

}  // namespace
}  // namespace grtc::sim
