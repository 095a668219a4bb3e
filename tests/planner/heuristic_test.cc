// The straight-line heuristic (paper, Algorithm 2) and its improved variant:
// the blocker it names, the constraints its targets satisfy, bounded search,
// determinism, retries, and the approach filter (a target the session could
// not approach is never proposed).
#include <fmt/format.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <numbers>

#include "grtc/common/errors.h"
#include "grtc/planner/push_problem.h"
#include "grtc/planner/straight_line_heuristic.h"
#include "grtc/planner/tuning_options.h"
#include "grtc/sim/grasp.h"
#include "grtc/sim/scene_generator.h"
#include "support/test_scenes.h"

namespace grtc::planner {
namespace {

using Clock = std::chrono::steady_clock;

HeuristicConfig paperConfig() {
  HeuristicConfig c;
  c.variant = HeuristicVariant::kPaper;
  return c;
}

// Improved, but on the direct line only, so the blocker is the paper's.
HeuristicConfig improvedDirectConfig() {
  HeuristicConfig c;
  c.alternative_yaw_offsets_rad.clear();
  c.via_front_lines = false;  // the direct line only
  return c;
}

// Goal straight ahead at the back of the shelf, at the start gripper's y.
sim::SceneSpec corridorSpec(const std::vector<sim::ObjectSpec>& others) {
  sim::SceneSpec spec;
  spec.model_name = "corridor";
  const Pose2 g = sim::gripperPoseForBase(spec.robot_base);
  spec.objects.push_back(sim::cylinderAt("goal", 1.70, g.y));
  for (const auto& o : others) spec.objects.push_back(o);
  spec.goal_name = "goal";
  return spec;
}

double startGripperY() { return sim::gripperPoseForBase(sim::SceneSpec{}.robot_base).y; }

std::shared_ptr<const sim::Scene> benchScene(int n) {
  char name[64];
  std::snprintf(name, sizeof name, "/scenes/bench/scene_%02d.xml", n);
  return sim::Scene::loadFile(std::string(GRTC_SOURCE_DIR) + name);
}

TEST(HeuristicFootprint, GripperAndWristInTheObjectBandForearmAbove) {
  sim::World world(test::load(test::easyReachSpec()));
  const RobotFootprint fp = robotFootprint(world.scene());
  EXPECT_NEAR(fp.band_z_min, sim::ShelfDims::kTableTopZ, 1e-9);
  EXPECT_NEAR(fp.band_z_max, sim::ShelfDims::kTableTopZ + 0.1, 1e-9);
  std::vector<std::string> names = fp.geoms;
  std::sort(names.begin(), names.end());
  EXPECT_EQ(names, (std::vector<std::string>{"finger_left", "finger_right", "palm", "wrist"}));
  for (size_t i = 0; i < fp.rects.size(); ++i) {
    if (fp.geoms[i] != "palm") continue;
    EXPECT_NEAR(fp.rects[i].cx, sim::RobotDims::kGripperX - 0.0875, 1e-9);
    EXPECT_NEAR(fp.rects[i].cy, sim::RobotDims::kGripperY, 1e-9);
    EXPECT_NEAR(fp.rects[i].half_x, 0.0425, 1e-9);
    EXPECT_NEAR(fp.rects[i].half_y, 0.05, 1e-9);
    EXPECT_NEAR(fp.rects[i].yaw, 0.0, 1e-9);
  }
}

TEST(HeuristicSweep, EndsGraspingTheGoalAndAnswersDiscQueries) {
  sim::World world(test::load(corridorSpec({})));
  StraightLineHeuristic h(paperConfig(), 1);
  const ReachSweep s = h.sweep(world);
  const Pose2 goal = world.objectPose(world.scene().goalIndex());
  EXPECT_TRUE(sim::graspStatusOf(world.scene(), s.end_base, goal.x, goal.y).reached());
  EXPECT_NEAR(s.start_base.x, world.robotPose().x, 1e-12);
  ASSERT_GE(s.volume.poses().size(), 2u);
  for (size_t i = 1; i < s.volume.poses().size(); ++i)  // steps of at most 5 mm here (no yaw)
    EXPECT_LE(std::hypot(s.volume.poses()[i].x - s.volume.poses()[i - 1].x,
                         s.volume.poses()[i].y - s.volume.poses()[i - 1].y), 0.005 + 1e-12);
  const double y = startGripperY();
  EXPECT_TRUE(s.intersectsDisc(1.45, y, 0.03));
  // Beside the fingers: their outer half span is 0.051 m.
  EXPECT_TRUE(s.intersectsDisc(1.45, y + 0.08, 0.03));
  EXPECT_FALSE(s.intersectsDisc(1.45, y + 0.09, 0.03));
  EXPECT_FALSE(s.intersectsDisc(1.45, 0.2, 0.03));
  EXPECT_TRUE(s.blockers.empty());
}

TEST(HeuristicBlocker, NamesTheObjectInTheCorridorNotTheOneBeside) {
  const double y = startGripperY();
  auto scene = test::load(corridorSpec({sim::cylinderAt("front", 1.45, y + 0.01),
                                        sim::cylinderAt("off", 1.45, 0.18)}));
  for (const HeuristicConfig& c : {paperConfig(), improvedDirectConfig()}) {
    sim::World world(scene);
    StraightLineHeuristic h(c, 3);
    const auto a = h.next(world, {});
    ASSERT_TRUE(a) << h.lastReason();
    EXPECT_FALSE(a->isReach());
    EXPECT_EQ(a->object, "front") << h.name();
    EXPECT_EQ(h.lastDecision().sweep.blockers.size(), 1u);
    EXPECT_NE(h.lastReason().find("the straight reach; front first"), std::string::npos) << h.lastReason();
  }
}

TEST(HeuristicBlocker, OfTwoInTheCorridorTheNearerOne) {
  const double y = startGripperY();
  auto scene = test::load(corridorSpec({sim::cylinderAt("far", 1.55, y - 0.01),
                                        sim::cylinderAt("near", 1.35, y + 0.02)}));
  sim::World world(scene);
  for (const HeuristicConfig& c : {paperConfig(), improvedDirectConfig()}) {
    StraightLineHeuristic h(c, 5);
    const auto a = h.next(world, {});
    ASSERT_TRUE(a) << h.lastReason();
    EXPECT_EQ(a->object, "near") << h.name();
    const ReachSweep& s = h.lastDecision().sweep;
    ASSERT_EQ(s.blockers.size(), 2u);
    EXPECT_LT(s.first_pose[0], s.first_pose[1]);
  }
}

TEST(HeuristicBlocker, NothingInTheWayMeansReach) {
  sim::World world(test::load(test::easyReachSpec()));
  for (HeuristicVariant v : {HeuristicVariant::kPaper, HeuristicVariant::kImproved}) {
    HeuristicConfig c;
    c.variant = v;
    StraightLineHeuristic h(c, 1);
    const auto a = h.next(world, {});
    ASSERT_TRUE(a);
    EXPECT_TRUE(a->isReach()) << h.lastReason();
  }
}

TEST(HeuristicBlocker, AFailedReachWidensTheSweep) {
  // "beside" is 1.5 cm outside the corridor: a fresh heuristic reaches; after
  // a failed reach it counts as a blocker; a successful push resets that.
  const double y = startGripperY();
  const double corridor = sim::kFingerOuterHalfSpanM + sim::ShelfDims::kCylinderRadius + HeuristicConfig{}.margin_m;
  auto scene = test::load(corridorSpec({sim::cylinderAt("beside", 1.50, y + corridor + 0.015)}));
  sim::World world(scene);
  StraightLineHeuristic h(improvedDirectConfig(), 2);
  EXPECT_TRUE(h.reconsidersFailedReach());
  ASSERT_TRUE(h.next(world, {}).value().isReach()) << h.lastReason();
  const ActionOutcome missed{HighLevelAction::reach(), false, "reach", "timeout"};
  const auto after_miss = h.next(world, {missed});
  ASSERT_TRUE(after_miss);
  EXPECT_FALSE(after_miss->isReach()) << h.lastReason();
  EXPECT_EQ(after_miss->object, "beside");
  const ActionOutcome pushed{HighLevelAction::push("beside", 1.50, 0.15), true, "", ""};
  EXPECT_TRUE(h.next(world, {missed, pushed}).value().isReach()) << h.lastReason();
  EXPECT_FALSE(StraightLineHeuristic(paperConfig(), 2).reconsidersFailedReach());
}

// Every constraint the heuristic claims for its targets, on the bench scenes.
void expectTargetConstraints(const sim::World& world, const HeuristicConfig& c,
                             const HeuristicDecision& d) {
  const auto& objects = world.scene().objects();
  const sim::MovableObject& o = objects[d.object];
  const double r = o.footprint_radius_m;
  const double x = d.target.x, y = d.target.y;
  const Pose2 p = world.objectPose(d.object);
  EXPECT_TRUE(world.scene().shelf().containsDisc(x, y, r + c.wall_margin_m - 1e-12)) << o.name;
  EXPECT_FALSE(d.sweep.intersectsDisc(x, y, r + c.margin_m)) << o.name;
  for (int j = 0; j < static_cast<int>(objects.size()); ++j) {
    if (j == d.object) continue;
    const Pose2 q = world.objectPose(j);
    EXPECT_GE(std::hypot(x - q.x, y - q.y), r + objects[j].footprint_radius_m + c.margin_m)
        << o.name << " against " << objects[j].name;
  }
  const double moved = std::hypot(x - p.x, y - p.y);
  if (d.target.near_regime) {
    EXPECT_LE(std::abs(x - p.x), c.near_radius_m);
    EXPECT_LE(std::abs(y - p.y), c.near_radius_m);
    EXPECT_GE(moved, c.min_move_m);
    EXPECT_LE(d.target.draws, c.near_draws);
  }
  if (c.variant == HeuristicVariant::kImproved) {
    EXPECT_GE(moved, c.target_radius_m);
  }
  EXPECT_LE(d.target.draws, c.max_draws);
}

/// A fresh heuristic's first proposal on each bench scene, for both variants
/// and seeds 1..`seeds`: `check(world, config, seed, heuristic, push)` for each
/// push (kImproved may find a line with no blocker: a reach is skipped).
template <class Check>
void forEachFirstBenchPush(uint64_t seeds, Check check) {
  for (int n = 1; n <= 10; ++n) {
    SCOPED_TRACE(fmt::format("scene {}", n));
    sim::World world(benchScene(n));
    for (HeuristicVariant v : {HeuristicVariant::kPaper, HeuristicVariant::kImproved}) {
      HeuristicConfig c;
      c.variant = v;
      for (uint64_t seed = 1; seed <= seeds; ++seed) {
        StraightLineHeuristic h(c, seed);
        const auto a = h.next(world, {});
        ASSERT_TRUE(a) << "scene " << n << ": " << h.lastReason();
        if (a->isReach()) continue;
        check(world, c, seed, h, *a);
      }
    }
  }
}

TEST(HeuristicTargets, SatisfyEveryConstraintOnTheBenchScenes) {
  int pushes = 0, near = 0;
  forEachFirstBenchPush(20, [&](const sim::World& world, const HeuristicConfig& c, uint64_t,
                                const StraightLineHeuristic& h, const HighLevelAction& a) {
    const HeuristicDecision& d = h.lastDecision();
    ASSERT_GE(d.object, 0);
    EXPECT_EQ(a.object, world.scene().objects()[d.object].name);
    EXPECT_EQ(a.x, d.target.x);
    EXPECT_EQ(a.y, d.target.y);
    if (c.variant == HeuristicVariant::kPaper) {
      EXPECT_EQ(d.object, d.sweep.blockers.front());
    }
    expectTargetConstraints(world, c, d);
    EXPECT_NO_THROW(validateAction(world.scene(), a));
    ++pushes;
    near += d.target.near_regime;
  });
  EXPECT_GT(pushes, 200);
  EXPECT_GT(near, pushes / 2);  // the bench scenes leave room near most blockers
}

// Unless the direct line's grasp puts a finger into a wall (rule g).
TEST(HeuristicTargets, ImprovedLineMeetsNoMoreObjectsThanTheDirectOne) {
  for (int n = 1; n <= 10; ++n) {
    sim::World world(benchScene(n));
    StraightLineHeuristic h(HeuristicConfig{}, 1);
    ASSERT_TRUE(h.next(world, {}));
    const ReachSweep direct = h.clearSweepWithYaw(world, h.sweep(world).end_gripper.yaw);
    if (!direct.end_clear) continue;
    EXPECT_LE(h.lastDecision().sweep.blockers.size(), direct.blockers.size()) << "scene " << n;
  }
}

std::shared_ptr<const sim::Scene> benchRealScene(int n) {
  char name[64];
  std::snprintf(name, sizeof name, "/scenes/bench_real/scene_%02d.xml", n);
  return sim::Scene::loadFile(std::string(GRTC_SOURCE_DIR) + name);
}

// Whether the robot at `base` (objects as in `world`) touches the shelf.
bool robotTouchesShelf(const sim::World& world, const Pose2& base) {
  sim::World w(world.scenePtr(), world.limits());
  w.restore(world.snapshot());
  w.setRobotPose(base);
  return w.checkState() == sim::Violation::kRobotTouchesShelf;
}

// Rule (g): bench_real/scene_01's goal is 2 mm from the back wall. The
// nominal grasp at the direct yaw (0.38) puts the right finger through the
// back wall; only a straight-in grasp (yaw about 0, the goal near the
// fingertips) clears it, and that line meets three objects, not one.
TEST(HeuristicEndPose, GoalAtTheBackWallGetsAStraightInLineWhoseGraspClearsTheShelf) {
  sim::World world(benchRealScene(1));
  const Pose2 goal = world.objectPose(world.scene().goalIndex());
  StraightLineHeuristic h(HeuristicConfig{}, 1);
  const ReachSweep nominal = h.sweep(world);
  EXPECT_NEAR(nominal.end_gripper.yaw, 0.38, 0.01);
  EXPECT_TRUE(robotTouchesShelf(world, nominal.end_base));
  EXPECT_FALSE(h.clearSweepWithYaw(world, nominal.end_gripper.yaw).end_clear);
  const auto a = h.next(world, {});
  ASSERT_TRUE(a && !a->isReach()) << h.lastReason();
  const ReachSweep& s = h.lastDecision().sweep;
  EXPECT_TRUE(s.end_clear);
  EXPECT_LE(std::abs(s.end_gripper.yaw), 0.05 + 1e-9) << h.lastReason();
  EXPECT_FALSE(robotTouchesShelf(world, s.end_base));
  EXPECT_TRUE(sim::graspStatusOf(world.scene(), s.end_base, goal.x, goal.y).reached());
  EXPECT_EQ(s.blockers.size(), 3u) << h.lastReason();
  EXPECT_NE(h.lastReason().find("puts the gripper into the shelf"), std::string::npos) << h.lastReason();
  // Switched off: the old line, one blocker, its grasp in the wall.
  HeuristicConfig off;
  off.clear_end_pose = false;
  StraightLineHeuristic old(off, 1);
  ASSERT_TRUE(old.next(world, {}));
  EXPECT_EQ(old.lastDecision().sweep.blockers.size(), 1u) << old.lastReason();
  EXPECT_TRUE(robotTouchesShelf(world, old.lastDecision().sweep.end_base));
}

// Rule (i): on bench_real/scene_10 (goal 6 mm from the back wall) the clear
// straight line from the start meets five objects; backing out and driving
// straight in along the grasp axis meets two.
TEST(HeuristicEndPose, ViaTheFrontMeetsFewerObjectsWhereTheDiagonalCrossesTheClutter) {
  sim::World world(benchRealScene(10));
  HeuristicConfig c;
  c.via_front_lines = false;
  StraightLineHeuristic straight(c, 1);
  ASSERT_TRUE(straight.next(world, {}));
  EXPECT_FALSE(straight.lastDecision().sweep.via_front);
  EXPECT_EQ(straight.lastDecision().sweep.blockers.size(), 5u) << straight.lastReason();
  c.via_front_lines = true;
  StraightLineHeuristic via(c, 1);
  ASSERT_TRUE(via.next(world, {}));
  const ReachSweep& s = via.lastDecision().sweep;
  EXPECT_TRUE(s.via_front) << via.lastReason();
  EXPECT_TRUE(s.end_clear);
  EXPECT_EQ(s.blockers.size(), 2u) << via.lastReason();
  // The sweep leaves the shelf: some pose has the gripper in front of the opening.
  double min_x = 1e9;
  for (const Pose2& b : s.volume.poses()) min_x = std::min(min_x, sim::gripperPoseOf(world.scene(), b).x);
  EXPECT_LT(min_x, world.scene().shelf().x_min);
}

// Rule (i) falls back to the line it replaced when none of its own blockers
// can be moved: on bench/scene_02 the line via the front meets only obj_3,
// which has no approachable target; the direct line's first blocker, obj_2,
// has one (without the fallback the heuristic said "reach anyway" at once).
TEST(HeuristicEndPose, ViaTheFrontGivesWayWhenNoneOfItsBlockersCanBeMoved) {
  sim::World world(benchScene(2));
  StraightLineHeuristic h(HeuristicConfig{}, 1);
  const std::optional<HighLevelAction> a = h.next(world, {});
  ASSERT_TRUE(a);
  EXPECT_FALSE(a->isReach()) << h.lastReason();
  EXPECT_EQ(a->object, "obj_2") << h.lastReason();
  EXPECT_FALSE(h.lastDecision().sweep.via_front);
  EXPECT_NE(h.lastReason().find("no blocker of the line via the front can be moved"), std::string::npos)
      << h.lastReason();
}

// Rule (g) on every bundled scene: whenever some clear grasp exists, the
// chosen line ends in one that holds the goal, and the start state is left as it was.
TEST(HeuristicEndPose, ChosenLineEndsInAClearGraspOnEveryBundledScene) {
  for (int set = 0; set < 2; ++set)
    for (int n = 1; n <= 10; ++n) {
      sim::World world(set == 0 ? benchScene(n) : benchRealScene(n));
      const sim::Snapshot before = world.snapshot();
      const Pose2 goal = world.objectPose(world.scene().goalIndex());
      StraightLineHeuristic h(HeuristicConfig{}, 1);
      ASSERT_TRUE(h.next(world, {}));
      EXPECT_TRUE(world.snapshot() == before);
      const ReachSweep& s = h.lastDecision().sweep;
      EXPECT_TRUE(s.end_clear) << "set " << set << " scene " << n << ": " << h.lastReason();
      EXPECT_FALSE(robotTouchesShelf(world, s.end_base)) << "set " << set << " scene " << n;
      EXPECT_TRUE(sim::graspStatusOf(world.scene(), s.end_base, goal.x, goal.y).reached())
          << "set " << set << " scene " << n;
    }
}


// 81 cylinders on a 0.065 m grid fill the shelf: 5 mm gaps, no free target.
sim::SceneSpec fullShelfSpec() {
  sim::SceneSpec spec;
  spec.model_name = "full_shelf";
  using S = sim::ShelfDims;
  for (int i = 0; i < 9; ++i)
    for (int j = 0; j < 9; ++j)
      spec.objects.push_back(sim::cylinderAt(fmt::format("o{}_{}", i, j),
                                             S::kInteriorXMin + 0.031 + 0.065 * i,
                                             S::kInteriorYMin + 0.031 + 0.065 * j));
  spec.goal_name = "o8_4";  // at the back, near the start gripper's y
  return spec;
}

TEST(HeuristicTargets, FullShelfGivesUpQuicklyWithAReason) {
  sim::World world(test::load(fullShelfSpec()));
  {
    StraightLineHeuristic h(paperConfig(), 1);
    const auto t0 = Clock::now();
    EXPECT_FALSE(h.next(world, {}));
    const double ms = std::chrono::duration<double, std::milli>(Clock::now() - t0).count();
    EXPECT_LT(ms, 1000.0);
    EXPECT_NE(h.lastReason().find("no free target for"), std::string::npos) << h.lastReason();
    EXPECT_NE(h.lastReason().find("after 2000 draws"), std::string::npos) << h.lastReason();
    std::printf("full shelf, paper: %.2f ms: %s\n", ms, h.lastReason().c_str());
  }
  HeuristicConfig c;
  c.reach_when_exhausted = false;
  StraightLineHeuristic h(c, 1);
  const auto t0 = Clock::now();
  EXPECT_FALSE(h.next(world, {}));
  const double ms = std::chrono::duration<double, std::milli>(Clock::now() - t0).count();
  EXPECT_LT(ms, 5000.0);  // every blocker on the line tries its 2000 draws
  EXPECT_NE(h.lastReason().find("no free target for"), std::string::npos) << h.lastReason();
  std::printf("full shelf, improved: %.2f ms\n", ms);
  // By default the improved variant tries the reach instead of ending.
  StraightLineHeuristic reaching(HeuristicConfig{}, 1);
  const auto a = reaching.next(world, {});
  ASSERT_TRUE(a);
  EXPECT_TRUE(a->isReach());
  EXPECT_NE(reaching.lastReason().find("reach anyway"), std::string::npos);
}

TEST(HeuristicDeterminism, SameSeedStateAndHistorySameAction) {
  sim::World world(benchScene(3));
  for (HeuristicVariant v : {HeuristicVariant::kPaper, HeuristicVariant::kImproved}) {
    HeuristicConfig c;
    c.variant = v;
    StraightLineHeuristic a(c, 42), b(c, 42), other(c, 43);
    const auto first = a.next(world, {});
    ASSERT_TRUE(first);
    EXPECT_EQ(a.next(world, {})->x, first->x);  // repeated calls do not drift
    const auto same = b.next(world, {});
    ASSERT_TRUE(same);
    EXPECT_EQ(same->object, first->object);
    EXPECT_EQ(same->x, first->x);
    EXPECT_EQ(same->y, first->y);
    const auto diff = other.next(world, {});
    ASSERT_TRUE(diff);
    EXPECT_TRUE(diff->x != first->x || diff->y != first->y);
  }
}

TEST(HeuristicImproved, RetriesAFailedObjectWithADifferentTargetThenMovesOn) {
  const double y = startGripperY();
  auto scene = test::load(corridorSpec({sim::cylinderAt("near", 1.35, y + 0.02),
                                        sim::cylinderAt("far", 1.55, y - 0.01)}));
  sim::World world(scene);
  HeuristicConfig c = improvedDirectConfig();
  StraightLineHeuristic h(c, 7);
  const auto first = h.next(world, {});
  ASSERT_TRUE(first && !first->isReach());
  ASSERT_EQ(first->object, "near");

  std::vector<ActionOutcome> history;
  auto fail = [&](const HighLevelAction& a, const char* phase) {
    history.push_back({a, false, phase, "timeout"});
  };
  fail(*first, "approach");
  const auto retry = h.next(world, history);
  ASSERT_TRUE(retry) << h.lastReason();
  EXPECT_EQ(retry->object, "near");
  EXPECT_GE(std::hypot(retry->x - first->x, retry->y - first->y), c.target_radius_m);
  EXPECT_NE(h.lastReason().find("(retry 1 of 2)"), std::string::npos) << h.lastReason();

  fail(*retry, "push");
  const auto second_retry = h.next(world, history);
  ASSERT_TRUE(second_retry);
  EXPECT_EQ(second_retry->object, "near");
  fail(*second_retry, "push");
  const auto moved_on = h.next(world, history);  // three failures: retries used up
  ASSERT_TRUE(moved_on);
  EXPECT_EQ(moved_on->object, "far") << h.lastReason();
  EXPECT_NE(h.lastReason().find("near failed 3 times"), std::string::npos) << h.lastReason();

  // A success in between starts the count again.
  history.push_back({HighLevelAction::push("far", 1.5, 0.15), true, "", ""});
  const auto after_success = h.next(world, history);
  ASSERT_TRUE(after_success);
  EXPECT_EQ(after_success->object, "near");

  // The paper variant has no memory: it names the first blocker again.
  StraightLineHeuristic paper(paperConfig(), 7);
  history.pop_back();
  EXPECT_EQ(paper.next(world, history)->object, "near");
}

// Rule (j): an object beside the straight corridor L0 (the first line) is in
// the way of the line from a robot moved to that side (L1). Out of L1 it can
// go back across into L0 or further out; with the line remembered, never
// into L0 while there is a target clear of both.
TEST(HeuristicImproved, RememberedLinesKeepTargetsOutOfTheEarlierCorridor) {
  const double y = startGripperY();
  auto scene = test::load(corridorSpec({sim::cylinderAt("b", 1.50, y + 0.12)}));
  const double r = scene->objects()[scene->objectIndex("b")].footprint_radius_m;
  int in_l0_without = 0, in_l0_with = 0;
  for (uint64_t seed = 1; seed <= 20; ++seed) {
    for (int remembered : {0, 2}) {
      HeuristicConfig c = improvedDirectConfig();
      c.remembered_lines = remembered;
      c.predict_next_line = false;  // rule (j) alone: (k) also keeps targets out of L0 here
      StraightLineHeuristic h(c, seed);
      sim::World world(scene);
      const auto first = h.next(world, {});
      ASSERT_TRUE(first && first->isReach()) << h.lastReason();  // b is beside L0
      const ReachSweep l0 = h.lastDecision().sweep;
      const Pose2 base = world.robotPose();
      world.setRobotPose({base.x, base.y + 0.2, base.yaw});
      const std::vector<ActionOutcome> history{{*first, false, "reach", "timeout"}};
      const auto second = h.next(world, history);
      ASSERT_TRUE(second && !second->isReach()) << h.lastReason();
      ASSERT_EQ(second->object, "b") << h.lastReason();
      const bool in_l0 = l0.intersectsDisc(second->x, second->y, r + c.margin_m);
      (remembered ? in_l0_with : in_l0_without) += in_l0;
      // The same history again: the same action (the second line replaces itself).
      const auto again = h.next(world, history);
      ASSERT_TRUE(again);
      EXPECT_EQ(again->x, second->x);
      EXPECT_EQ(again->y, second->y);
    }
  }
  std::printf("targets in L0: %d without memory, %d with\n", in_l0_without, in_l0_with);
  EXPECT_GT(in_l0_without, 0);  // the scenario matters
  EXPECT_EQ(in_l0_with, 0);
  HeuristicConfig bad;
  bad.remembered_lines = -1;
  EXPECT_THROW(StraightLineHeuristic(bad, 1), InputError);
}

// Rule (k): a push succeeds once the object's centre is in the target disc,
// so a straight push leaves it target_radius_m short of the target. With the
// prediction on, the landing point is clear of the current line (and of the
// line from where the robot will stand) whenever a candidate allows it.
TEST(HeuristicImproved, PredictedLandingLeavesTheLineClear) {
  const double y = startGripperY();
  auto scene = test::load(corridorSpec({sim::cylinderAt("b", 1.50, y)}));
  const double r = scene->objects()[scene->objectIndex("b")].footprint_radius_m;
  const Pose2 b{1.50, y, 0.0};
  int landing_in_line[2] = {0, 0};
  int passed_over = 0;
  for (uint64_t seed = 1; seed <= 20; ++seed) {
    for (bool predict : {false, true}) {
      HeuristicConfig c = improvedDirectConfig();
      c.predict_next_line = predict;
      c.weights.sweep_clearance = 0;  // the score alone no longer keeps the whole disc clear
      StraightLineHeuristic h(c, seed);
      sim::World world(scene);
      const auto a = h.next(world, {});
      ASSERT_TRUE(a && a->object == "b") << h.lastReason();
      const double dx = a->x - b.x, dy = a->y - b.y, d = std::hypot(dx, dy);
      const double f = (d - c.target_radius_m) / d;
      landing_in_line[predict] += h.lastDecision().sweep.intersectsDisc(b.x + f * dx, b.y + f * dy, r + c.margin_m);
      if (predict) passed_over += h.lastDecision().target.in_next_line;
    }
  }
  std::printf("landing in the line: %d without the prediction, %d with (%d candidates passed over)\n",
              landing_in_line[0], landing_in_line[1], passed_over);
  EXPECT_GT(landing_in_line[0], 0);  // the scenario matters
  EXPECT_EQ(landing_in_line[1], 0);
  HeuristicConfig bad;
  bad.max_next_line_checks = 0;
  EXPECT_THROW(StraightLineHeuristic(bad, 1), InputError);
}

// --- The approach filter -----------------------------------------------------

HeuristicConfig unfiltered(HeuristicConfig c) {
  c.require_approach_state = false;
  return c;
}

bool approachable(const sim::World& world, const HighLevelAction& a) {
  return !approachStates(world, world.scene().objectIndex(a.object), a.x, a.y).empty();
}

// Goal and blocker 0.14 m from the right wall (y = -0.2), so the reach line
// runs towards that wall. The blocker's way out of the corridor is away from
// the wall (+y): the side approaching state for that push lies beyond the
// wall, the in-hand one past the yaw limit (or rotated so far the push would
// miss), so most unfiltered first choices cannot be approached. Over 20
// seeds: whenever the unfiltered choice has no approaching state, the
// filtered one (same seed, same draws) has one, the skipped targets are
// counted and the reason says so; otherwise nothing changes.
sim::SceneSpec nearWallCorridorSpec() {
  sim::SceneSpec spec = corridorSpec({sim::cylinderAt("front", 1.45, -0.2)});
  spec.objects[0].y = -0.2;  // the goal
  return spec;
}

TEST(HeuristicApproachFilter, FirstChoiceWithoutApproachStateIsSkipped) {
  auto scene = test::load(nearWallCorridorSpec());
  sim::World world(scene);
  for (const HeuristicConfig& c : {paperConfig(), improvedDirectConfig()}) {
    int blocked_first_choices = 0;
    for (uint64_t seed = 1; seed <= 20; ++seed) {
      StraightLineHeuristic raw(unfiltered(c), seed), h(c, seed);
      const auto first = raw.next(world, {});
      ASSERT_TRUE(first && !first->isReach()) << raw.lastReason();
      EXPECT_EQ(raw.lastDecision().filtered, 0);
      const auto a = h.next(world, {});
      ASSERT_TRUE(a && !a->isReach()) << h.lastReason();
      EXPECT_EQ(a->object, "front");
      EXPECT_TRUE(approachable(world, *a)) << h.name() << " seed " << seed << ": " << h.lastReason();
      expectTargetConstraints(world, c, h.lastDecision());
      if (approachable(world, *first)) {
        // The first choice passes: the filter changes nothing.
        EXPECT_EQ(a->x, first->x);
        EXPECT_EQ(a->y, first->y);
        EXPECT_EQ(h.lastDecision().filtered, 0);
        EXPECT_EQ(h.lastReason(), raw.lastReason());
        continue;
      }
      ++blocked_first_choices;
      EXPECT_TRUE(a->x != first->x || a->y != first->y);
      EXPECT_GT(h.lastDecision().filtered, 0);
      EXPECT_EQ(h.lastDecision().target.filtered, h.lastDecision().filtered);
      EXPECT_EQ(h.filteredProposals(), h.lastDecision().filtered);
      EXPECT_NE(h.lastReason().find("without an approach state skipped"), std::string::npos)
          << h.lastReason();
      std::printf("%s seed %llu: %s\n", h.name().c_str(), static_cast<unsigned long long>(seed),
                  h.lastReason().c_str());
    }
    EXPECT_GT(blocked_first_choices, 0) << "the scene no longer tests the filter for "
                                        << StraightLineHeuristic(c, 1).name();
  }
}

// The filter counts over the session and is deterministic: a repeated call
// gives the same action and counts again; the counter is the sum.
TEST(HeuristicApproachFilter, CounterSumsOverCallsAndNextStaysDeterministic) {
  auto scene = test::load(nearWallCorridorSpec());
  sim::World world(scene);
  for (const HeuristicConfig& c : {paperConfig(), improvedDirectConfig()}) {
    StraightLineHeuristic a(c, 3), b(c, 3);
    long long sum = 0;
    for (size_t k = 0; k < 6; ++k) {
      std::vector<ActionOutcome> history(k);  // a new random stream per call
      const auto x = a.next(world, history);
      sum += a.lastDecision().filtered;
      const auto again = a.next(world, history);
      sum += a.lastDecision().filtered;
      const auto other = b.next(world, history);
      ASSERT_TRUE(x && again && other);
      EXPECT_EQ(again->x, x->x);
      EXPECT_EQ(again->y, x->y);
      EXPECT_EQ(other->x, x->x);
      EXPECT_EQ(other->y, x->y);
      EXPECT_EQ(b.lastDecision().filtered, a.lastDecision().filtered);
    }
    EXPECT_EQ(a.filteredProposals(), sum);
    EXPECT_GT(sum, 0);
  }
}

// An object pressed against the right wall, met by a reach line running
// towards that wall (goal at its back corner): every push of it needs the gripper in the wall, past the yaw
// limit or rotated so far it would miss the target. kImproved passes it over
// (like an object without a free target) and pushes the next blocker, which
// can be approached; kPaper, memoryless, gives up on it with the reason.
TEST(HeuristicApproachFilter, ObjectPressedAgainstAWallIsPassedOver) {
  using S = sim::ShelfDims;
  const double wall_y = S::kInteriorYMin + S::kCylinderRadius + 0.001;
  sim::SceneSpec spec;
  spec.model_name = "wall_pressed";
  spec.objects.push_back(sim::cylinderAt("goal", 1.72, -0.28));
  spec.objects.push_back(sim::cylinderAt("pressed", 1.55, wall_y));
  spec.objects.push_back(sim::cylinderAt("free", 1.30, -0.12));
  spec.goal_name = "goal";
  auto scene = test::load(spec);
  sim::World world(scene);
  const int pressed = world.scene().objectIndex("pressed");
  {
    StraightLineHeuristic raw(unfiltered(improvedDirectConfig()), 1);
    ASSERT_TRUE(raw.next(world, {}));
    const ReachSweep& s = raw.lastDecision().sweep;
    ASSERT_GE(s.blockers.size(), 2u) << raw.lastReason();
    ASSERT_EQ(s.blockers[0], world.scene().objectIndex("free")) << raw.lastReason();
    ASSERT_EQ(s.blockers[1], pressed) << raw.lastReason();
  }
  // Whatever the target in the shelf (away from the wall), "pressed" cannot be approached.
  const Pose2 o = world.objectPose(pressed);
  for (int k = 0; k <= 8; ++k) {
    const double dir = k * std::numbers::pi / 8, d = 0.2;
    EXPECT_TRUE(approachStates(world, pressed, o.x + d * std::cos(dir), o.y + d * std::sin(dir)).empty())
        << "direction " << dir;
  }
  // History: "free" failed 3 times, so kImproved moves on to "pressed".
  std::vector<ActionOutcome> history;
  for (int i = 0; i < 3; ++i)
    history.push_back({HighLevelAction::push("free", 1.3, 0.1 + 0.05 * i), false, "push", "timeout"});
  HeuristicConfig c = improvedDirectConfig();
  c.reach_when_exhausted = false;
  c.more_candidates_when_filtered = false;  // one batch: the near targets, all away from the wall
  StraightLineHeuristic h(c, 1);
  EXPECT_FALSE(h.next(world, history)) << h.lastReason();
  EXPECT_GT(h.lastDecision().filtered, 0);
  EXPECT_EQ(h.lastDecision().object, pressed);
  EXPECT_FALSE(h.lastDecision().target.found);
  EXPECT_NE(h.lastReason().find("no target for pressed with an approach state"), std::string::npos)
      << h.lastReason();
  // Unfiltered it would have proposed a push of "pressed" that fails.
  StraightLineHeuristic raw(unfiltered(c), 1);
  const auto doomed = raw.next(world, history);
  ASSERT_TRUE(doomed && !doomed->isReach()) << raw.lastReason();
  EXPECT_EQ(doomed->object, "pressed");
  EXPECT_FALSE(approachable(world, *doomed));
  // (h) More batches reach the whole shelf: a push along the wall towards the
  // front, approached from behind, is one that can be done.
  c.more_candidates_when_filtered = true;
  StraightLineHeuristic deeper(c, 1);
  const auto along = deeper.next(world, history);
  ASSERT_TRUE(along && !along->isReach()) << deeper.lastReason();
  EXPECT_EQ(along->object, "pressed");
  EXPECT_TRUE(approachable(world, *along)) << deeper.lastReason();
  EXPECT_LT(along->x, o.x) << deeper.lastReason();
}

// The paper variant keeps drawing past unapproachable targets, but no
// further than max_approach_checks: an object nothing can approach ends the
// session quickly with a reason.
TEST(HeuristicApproachFilter, PaperGivesUpOnAnUnapproachableBlockerQuickly) {
  using S = sim::ShelfDims;
  const double wall_y = S::kInteriorYMin + S::kCylinderRadius + 0.001;
  sim::SceneSpec spec;
  spec.model_name = "wall_pressed_only";
  spec.objects.push_back(sim::cylinderAt("goal", 1.72, -0.28));
  spec.objects.push_back(sim::cylinderAt("pressed", 1.55, wall_y));
  spec.goal_name = "goal";
  sim::World world(test::load(spec));
  ASSERT_EQ(StraightLineHeuristic(paperConfig(), 1).sweep(world).blockers,
            std::vector<int>{world.scene().objectIndex("pressed")});
  StraightLineHeuristic h(paperConfig(), 1);
  const auto t0 = Clock::now();
  EXPECT_FALSE(h.next(world, {}));
  const double ms = std::chrono::duration<double, std::milli>(Clock::now() - t0).count();
  EXPECT_EQ(h.lastDecision().filtered, h.config().max_approach_checks);
  EXPECT_NE(h.lastReason().find(fmt::format("no target for pressed with an approach state: {} without one",
                                            h.config().max_approach_checks)),
            std::string::npos)
      << h.lastReason();
  EXPECT_LT(ms, 2000.0);
  std::printf("unapproachable blocker, paper: %.2f ms for %d checks: %s\n", ms,
              h.lastDecision().filtered, h.lastReason().c_str());
  // The improved variant reaches instead (reach_when_exhausted).
  StraightLineHeuristic improved(improvedDirectConfig(), 1);
  const auto a = improved.next(world, {});
  ASSERT_TRUE(a);
  EXPECT_TRUE(a->isReach()) << improved.lastReason();
}

// The heuristic checks in one scratch world per scene; that gives what the
// session's call (a fresh world each time) gives.
TEST(HeuristicApproachFilter, ScratchWorldGivesTheSessionsApproachStates) {
  sim::World world(benchScene(4));
  sim::World scratch(world.scenePtr());
  int non_empty = 0, empty = 0;
  for (int i = 0; i < static_cast<int>(world.scene().objects().size()); ++i) {
    if (i == world.scene().goalIndex()) continue;
    const Pose2 o = world.objectPose(i);
    for (int k = 0; k < 8; ++k) {
      const double dir = k * std::numbers::pi / 4;
      const double x = o.x + 0.2 * std::cos(dir), y = o.y + 0.2 * std::sin(dir);
      const auto fresh = approachStates(world, i, x, y);
      const auto reused = approachStates(scratch, world, i, x, y);
      ASSERT_EQ(fresh.size(), reused.size());
      for (size_t j = 0; j < fresh.size(); ++j) {
        EXPECT_EQ(fresh[j].kind, reused[j].kind);
        EXPECT_EQ(fresh[j].gripper.x, reused[j].gripper.x);
        EXPECT_EQ(fresh[j].gripper.yaw, reused[j].gripper.yaw);
        EXPECT_EQ(fresh[j].rotation_rad, reused[j].rotation_rad);
      }
      (fresh.empty() ? empty : non_empty) += 1;
    }
  }
  EXPECT_GT(empty, 0);
  EXPECT_GT(non_empty, 0);
}

// What the sessions on the bench scenes see first: a push the session can approach.
TEST(HeuristicApproachFilter, BenchFirstProposalsCanBeApproached) {
  int pushes = 0, were_blocked = 0;
  forEachFirstBenchPush(5, [&](const sim::World& world, const HeuristicConfig& c, uint64_t seed,
                               const StraightLineHeuristic& h, const HighLevelAction& a) {
    EXPECT_TRUE(approachable(world, a)) << h.lastReason();
    ++pushes;
    StraightLineHeuristic raw(unfiltered(c), seed);
    const auto r = raw.next(world, {});
    were_blocked += r && !r->isReach() && !approachable(world, *r);
  });
  std::printf("bench first proposals: %d pushes, %d unfiltered ones could not be approached\n", pushes,
              were_blocked);
  EXPECT_GT(pushes, 50);
}

// Rule (h): on bench_real/scene_09 (goal against the right wall, two objects
// in a row in front of it along that wall), with seed 3, none of the first 40
// candidates of either blocker can be approached. One batch gives up on each
// after 40 checks and proposes a reach (a session that failed in 60 s); more
// batches find a push that can be approached (sessions that then succeeded,
// BENCHMARKS.md run E). Deterministic.
TEST(HeuristicApproachFilter, MoreBatchesFindAnApproachableTargetWhereTheFirstHasNone) {
  sim::World world(benchRealScene(9));
  HeuristicConfig one;
  one.more_candidates_when_filtered = false;
  StraightLineHeuristic h1(one, 3);
  const auto a1 = h1.next(world, {});
  ASSERT_TRUE(a1);
  EXPECT_TRUE(a1->isReach()) << h1.lastReason();
  EXPECT_EQ(h1.lastDecision().filtered, 2 * one.candidates) << h1.lastReason();
  const HeuristicConfig more;  // the default
  ASSERT_TRUE(more.more_candidates_when_filtered);
  StraightLineHeuristic h(more, 3);
  const auto a = h.next(world, {});
  ASSERT_TRUE(a);
  ASSERT_FALSE(a->isReach()) << h.lastReason();
  EXPECT_TRUE(approachable(world, *a)) << h.lastReason();
  EXPECT_GT(h.lastDecision().filtered, one.candidates) << h.lastReason();
  EXPECT_LE(h.lastDecision().filtered, 2 * more.max_approach_checks) << h.lastReason();
  std::printf("scene_09 seed 3: %s after %d filtered: %s\n", describe(*a).c_str(), h.lastDecision().filtered,
              h.lastReason().c_str());
  StraightLineHeuristic again(more, 3);
  again.next(world, {});
  EXPECT_EQ(again.lastReason(), h.lastReason());
}

TEST(HeuristicConfigCheck, RejectsOutOfRangeValues) {
  HeuristicConfig c;
  c.max_draws = 0;
  EXPECT_THROW(StraightLineHeuristic(c, 1), InputError);
  c = {};
  c.sweep_step_m = 0;
  EXPECT_THROW(StraightLineHeuristic(c, 1), InputError);
  c = {};
  c.max_approach_checks = 0;
  EXPECT_THROW(StraightLineHeuristic(c, 1), InputError);
  c = {};
  c.end_shift_step_m = 0;
  EXPECT_THROW(StraightLineHeuristic(c, 1), InputError);
  c = {};
  c.end_depth_max_shift_m = -0.01;
  EXPECT_THROW(StraightLineHeuristic(c, 1), InputError);
  EXPECT_EQ(StraightLineHeuristic(paperConfig(), 1).name(), "straight-line-paper");
  EXPECT_EQ(StraightLineHeuristic(HeuristicConfig{}, 1).name(), "straight-line-improved");
}

// The named options of grtc-bench's grtc-heuristic-with and grtc-guide --with.
TEST(HeuristicTuningOptions, SetsTheSearchKeysAndRejectsBadOnes) {
  HeuristicConfig hc;
  GuidedConfig gc;
  applyTuningOptions("more_candidates_when_filtered=0+candidates=20+max_approach_checks=50+predict_next_line=0", hc,
                     gc, "test");
  EXPECT_FALSE(hc.more_candidates_when_filtered);
  EXPECT_EQ(hc.candidates, 20);
  EXPECT_EQ(hc.max_approach_checks, 50);
  EXPECT_FALSE(hc.predict_next_line);
  try {
    applyTuningOptions("max_approach_checks=0", hc, gc, "--with");
    ADD_FAILURE() << "max_approach_checks=0 accepted";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("max_approach_checks"), std::string::npos) << e.what();
  }
  try {
    applyTuningOptions("candidates=many", hc, gc, "--with");
    ADD_FAILURE() << "candidates=many accepted";
  } catch (const InputError& e) {
    EXPECT_EQ(std::string(e.what()), "--with: candidates: 'many' is not a number");
  }
}

TEST(HeuristicTiming, NextIsFastOnTheBenchScenes) {
  for (HeuristicVariant v : {HeuristicVariant::kPaper, HeuristicVariant::kImproved}) {
    HeuristicConfig c;
    c.variant = v;
    double total_ms = 0.0, worst_ms = 0.0;
    int calls = 0;
    for (int n = 1; n <= 10; ++n) {
      sim::World world(benchScene(n));
      StraightLineHeuristic h(c, 1);
      h.next(world, {});  // the footprint is computed once per scene
      for (uint64_t k = 0; k < 10; ++k) {
        std::vector<ActionOutcome> history(k);  // a new random stream per call
        const auto t0 = Clock::now();
        h.next(world, history);
        const double ms = std::chrono::duration<double, std::milli>(Clock::now() - t0).count();
        total_ms += ms, worst_ms = std::max(worst_ms, ms), ++calls;
      }
    }
    std::printf("next() %s: mean %.3f ms, worst %.3f ms over %d calls\n",
                v == HeuristicVariant::kPaper ? "paper" : "improved", total_ms / calls, worst_ms,
                calls);
    EXPECT_LT(worst_ms, 500.0);  // generous: a bound, not a benchmark
  }
}

}  // namespace
}  // namespace grtc::planner
