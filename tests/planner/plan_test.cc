// Plan re-simulation and the plan file.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

#include "grtc/common/errors.h"
#include "grtc/planner/plan.h"
#include "support/test_scenes.h"

namespace grtc::planner {
namespace {

const WorldGoalTest kGoal = [](const sim::World& w) { return w.goalReached(); };

TEST(Resimulate, StraightDriveReachesGoal) {
  // Goal 0.25 m ahead; the object centre must travel to the grasp window,
  // about 0.25 m, so 6 s at 0.05 m/s gets it into the gripper.
  sim::World world(test::load(test::easyReachSpec(0.25)));
  const sim::Snapshot start = world.snapshot();
  Plan plan{{{0.05, 0, 0}, {0.05, 0, 0}, {0.05, 0, 0}, {0.05, 0, 0}, {0.05, 0, 0}}, {1, 1, 1, 1, 1}};
  Resimulation r = resimulate(world, start, plan, kGoal);
  EXPECT_TRUE(r.valid);
  EXPECT_TRUE(r.goal_reached);
  EXPECT_EQ(r.states.size(), 6u);
  EXPECT_NEAR(r.states.back().robot.x - r.states.front().robot.x, 0.25, 3e-3);

  // Stopping short leaves the object outside the gripper: not a success.
  plan.controls.resize(2), plan.durations_s.resize(2);
  r = resimulate(world, start, plan, kGoal);
  EXPECT_TRUE(r.valid);
  EXPECT_FALSE(r.goal_reached);
  EXPECT_FALSE(r.ok());
}

TEST(Resimulate, ReportsViolationAndWhere) {
  sim::World world(test::load(test::easyReachSpec(0.25)));
  const sim::Snapshot start = world.snapshot();
  // 0.2 m into the shelf, then sideways into the left wall: the left finger's
  // outer face starts 0.241 m from it, so contact comes during control 4 at
  // the earliest (dragging the goal object sideways slows the gripper a little).
  Plan plan{{{0.1, 0, 0}, {0.1, 0, 0}, {0, 0.1, 0}, {0, 0.1, 0}, {0, 0.1, 0}, {0, 0.1, 0}},
            std::vector<double>(6, 1.0)};
  const Resimulation r = resimulate(world, start, plan, kGoal);
  EXPECT_FALSE(r.valid);
  EXPECT_EQ(r.violation, sim::Violation::kRobotTouchesShelf);
  EXPECT_GE(r.failed_control, 4);
  EXPECT_LE(r.failed_control, 5);
  EXPECT_FALSE(r.goal_reached);
}

TEST(PlanFile, RoundTripsControls) {
  sim::World world(test::load(test::easyReachSpec(0.25)));
  Plan plan{{{0.05, -0.01, 0.02}, {0.01, 0.0, -0.03}}, {1.0, 0.455}};
  const Resimulation r = resimulate(world, world.snapshot(), plan, kGoal);
  const std::string path = testing::TempDir() + "/plan_roundtrip.json";
  writePlanFile(path, {"easy", "kpiece", 7, 1.5, 0.005}, plan, r.states, {"goal", "side"});
  const Plan back = readPlanFile(path);
  ASSERT_EQ(back.controls.size(), 2u);
  EXPECT_EQ(back.controls[0].vy, -0.01);
  EXPECT_EQ(back.controls[1].wz, -0.03);
  EXPECT_EQ(back.durations_s[1], 0.455);
}

TEST(PlanFile, RejectsBadFiles) {
  const std::string dir = testing::TempDir();
  EXPECT_THROW(readPlanFile(dir + "/does_not_exist.json"), InputError);
  auto write = [&](const std::string& name, const std::string& text) {
    std::ofstream(dir + "/" + name) << text;
    return dir + "/" + name;
  };
  EXPECT_THROW(readPlanFile(write("p1.json", "{not json")), InputError);
  EXPECT_THROW(readPlanFile(write("p2.json", R"({"format":"other","controls":[]})")), InputError);
  try {
    readPlanFile(write("p3.json", R"({"format":"grtc-plan","controls":[{"vx":0,"vy":0,"duration_s":1}]})"));
    FAIL() << "missing wz accepted";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("controls[0]"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("wz"), std::string::npos) << e.what();
  }
  EXPECT_THROW(readPlanFile(write("p4.json", R"({"format":"grtc-plan","controls":[{"vx":0,"vy":0,"wz":0,"duration_s":0}]})")),
               InputError);
}

}  // namespace
}  // namespace grtc::planner
