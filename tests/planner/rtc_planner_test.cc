// RRT and KPIECE solve an easy scene (goal not blocked) with a fixed seed; the
// same seed gives the same plan; every reported plan survives re-simulation.
#include <gtest/gtest.h>

#include "grtc/common/errors.h"
#include "grtc/planner/rtc_planner.h"
#include "support/test_scenes.h"

namespace grtc::planner {
namespace {

// The bundled easy scene: goal 0.35 m straight ahead, three objects off the way.
std::shared_ptr<const sim::Scene> easyScene() {
  return sim::Scene::loadFile(std::string(GRTC_SOURCE_DIR) + "/scenes/easy.xml");
}

PlanResult planEasy(PlannerKind kind, unsigned seed) {
  auto scene = easyScene();
  sim::World world(scene);
  RtcConfig config;
  config.planner = kind;
  config.seed = seed;
  config.time_limit_s = 120.0;  // generous: these seeds solve it in well under 1 s here
  return planRtc(scene, world.snapshot(), reachGoal(), config);
}

void expectVerified(const PlanResult& r) {
  ASSERT_TRUE(r.success) << r.failure_reason;
  EXPECT_TRUE(r.exact);
  EXPECT_TRUE(r.verified);
  ASSERT_FALSE(r.plan.controls.empty());
  EXPECT_EQ(r.plan.controls.size(), r.plan.durations_s.size());
  EXPECT_EQ(r.resim.states.size(), r.plan.controls.size() + 1);
  for (const sim::Twist& t : r.plan.controls) {  // within the reach bounds
    EXPECT_LE(std::abs(t.vx), 0.05 + 1e-12);
    EXPECT_LE(std::abs(t.vy), 0.05 + 1e-12);
    EXPECT_LE(std::abs(t.wz), 0.05 + 1e-12);
  }
}

TEST(RtcPlanner, KpieceSolvesEasyScene) { expectVerified(planEasy(PlannerKind::kKpiece, 1)); }

TEST(RtcPlanner, RrtSolvesEasyScene) { expectVerified(planEasy(PlannerKind::kRrt, 1)); }

TEST(RtcPlanner, SameSeedSamePlan) {
  const PlanResult a = planEasy(PlannerKind::kRrt, 2);
  const PlanResult b = planEasy(PlannerKind::kRrt, 2);
  ASSERT_TRUE(a.success && b.success);
  ASSERT_EQ(a.plan.controls.size(), b.plan.controls.size());
  for (size_t i = 0; i < a.plan.controls.size(); ++i) {
    EXPECT_EQ(a.plan.controls[i].vx, b.plan.controls[i].vx);
    EXPECT_EQ(a.plan.controls[i].vy, b.plan.controls[i].vy);
    EXPECT_EQ(a.plan.controls[i].wz, b.plan.controls[i].wz);
    EXPECT_EQ(a.plan.durations_s[i], b.plan.durations_s[i]);
  }
  const PlanResult c = planEasy(PlannerKind::kRrt, 3);
  ASSERT_TRUE(c.success);
  EXPECT_FALSE(c.plan.controls.size() == a.plan.controls.size() &&
               c.plan.controls[0].vx == a.plan.controls[0].vx)
      << "different seeds should explore differently";
}

TEST(RtcPlanner, ReportsTimeoutWithoutPlan) {
  auto scene = test::load(test::easyReachSpec(0.25));
  sim::World world(scene);
  RtcConfig config;
  config.time_limit_s = 0.05;  // far too little for 1 s physics segments at this rate
  const PlanResult r = planRtc(scene, world.snapshot(), reachGoal(), config);
  EXPECT_FALSE(r.success);
  EXPECT_EQ(r.failure_reason, "timeout");
  EXPECT_TRUE(r.plan.controls.empty());
}

TEST(RtcPlanner, SamplingLimitCapsTheSamplingAfterTheStraightPaths) {
  auto scene = easyScene();
  sim::World world(scene);
  RtcConfig config;
  config.time_limit_s = 30.0;
  config.sampling_limit_s = 0.0;  // straight paths only (none here: try_direct is off)
  const PlanResult none = planRtc(scene, world.snapshot(), reachGoal(), config);
  EXPECT_FALSE(none.success);
  EXPECT_EQ(none.failure_reason, "timeout");
  EXPECT_EQ(none.stats.propagations, 0);
  EXPECT_LT(none.planning_time_s, 1.0);
  // The straight reach is taken whatever the cap.
  config.try_direct = true;
  const PlanResult direct = planRtc(scene, world.snapshot(), reachGoal(), config);
  ASSERT_TRUE(direct.success) << direct.failure_reason;
  EXPECT_TRUE(direct.direct);
  // Sampling stops at the cap, long before the time limit (0.05 s is far too
  // little for this reach, as ReportsTimeoutWithoutPlan shows).
  auto blocked = test::load(test::easyReachSpec(0.25));
  sim::World bw(blocked);
  config.try_direct = false;
  config.time_limit_s = 30.0;
  config.sampling_limit_s = 0.05;
  const PlanResult capped = planRtc(blocked, bw.snapshot(), reachGoal(), config);
  EXPECT_FALSE(capped.success);
  EXPECT_LT(capped.planning_time_s, 10.0);
  config.sampling_limit_s = -1;
  EXPECT_THROW(planRtc(blocked, bw.snapshot(), reachGoal(), config), InputError);
}

TEST(RtcPlanner, DirectPathLimitDrivesOnlyTheFirstPaths) {
  auto scene = easyScene();
  sim::World world(scene);
  // A first path that goes nowhere (the robot stays put: no grasp), then the
  // reach's own straight paths.
  GoalSpec goal = reachGoal();
  const auto own = goal.direct_paths;
  goal.direct_paths = [own](const sim::World& w) {
    std::vector<BasePath> paths{{w.robotPose()}};
    for (const BasePath& p : own(w)) paths.push_back(p);
    return paths;
  };
  RtcConfig config;
  config.time_limit_s = 30.0;
  config.try_direct = true;
  config.sampling_limit_s = 0.0;
  config.direct_path_limit = 1;
  EXPECT_FALSE(planRtc(scene, world.snapshot(), goal, config).success);
  config.direct_path_limit = 2;
  const PlanResult r = planRtc(scene, world.snapshot(), goal, config);
  ASSERT_TRUE(r.success) << r.failure_reason;
  EXPECT_TRUE(r.direct);
  config.direct_path_limit = -1;
  EXPECT_THROW(planRtc(scene, world.snapshot(), goal, config), InputError);
}

TEST(RtcPlanner, RejectsBadConfiguration) {
  auto scene = test::load(test::easyReachSpec(0.25));
  sim::World world(scene);
  RtcConfig config;
  config.time_limit_s = -1;
  EXPECT_THROW(planRtc(scene, world.snapshot(), reachGoal(), config), InputError);
  config.time_limit_s = 1;
  config.goal_bias = 1.5;
  EXPECT_THROW(planRtc(scene, world.snapshot(), reachGoal(), config), InputError);
  config.goal_bias = 0.1;
  EXPECT_THROW(planRtc(scene, sim::Snapshot(3, 0.0), reachGoal(), config), InputError);
}

TEST(RtcPlanner, PlannerNames) {
  EXPECT_EQ(parsePlannerKind("rrt"), PlannerKind::kRrt);
  EXPECT_EQ(parsePlannerKind("kpiece"), PlannerKind::kKpiece);
  EXPECT_FALSE(parsePlannerKind("prm").has_value());
}

}  // namespace
}  // namespace grtc::planner
