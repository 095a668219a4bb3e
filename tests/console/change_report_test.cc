// What an action changed, for the operator: the pushed object against its
// target disc, the goal's move, every other object that moved more than 1 cm
// (largest first), shown in the status area and on the map (old positions
// dimmed, the goal's highlighted) once the outcome and a later state arrived,
// and gone when the next action is sent.
#include <gtest/gtest.h>

#include "console_fixture.h"
#include "grtc/console/change_report.h"
#include "grtc/console/map_view.h"

namespace grtc::console {
namespace {

grtc_msgs::world_state_t state(int64_t id, std::vector<std::pair<std::string, std::pair<double, double>>> objects,
                               const std::string& goal) {
  grtc_msgs::world_state_t w{};
  w.state_id = id;
  w.goal_object = goal;
  for (const auto& [name, xy] : objects) {
    w.object_names.push_back(name);
    w.object_poses.push_back({xy.first, xy.second, 0.0});
  }
  w.num_objects = static_cast<int32_t>(w.object_names.size());
  return w;
}

TEST(ChangeReport, PushedAgainstItsTargetGoalAndOthers) {
  const auto before = state(1, {{"obj_1", {1.0, 0.0}}, {"obj_2", {1.2, 0.1}}, {"obj_3", {1.3, -0.1}}, {"goal", {1.5, 0.0}}}, "goal");
  const auto after = state(5, {{"obj_1", {1.07, 0.02}}, {"obj_2", {1.205, 0.1}}, {"obj_3", {1.3, -0.27}}, {"goal", {1.5, 0.04}}}, "goal");
  const ChangeReport r = changeReport(before, after, "push obj_1 to (1.1, 0.0)", "obj_1", 1.1, 0.0, 0.1);
  EXPECT_NEAR(r.pushed_to_target_m, std::hypot(0.03, 0.02), 1e-9);
  EXPECT_TRUE(r.pushed_inside);
  EXPECT_NEAR(r.goal.distance_m(), 0.04, 1e-9);
  ASSERT_EQ(r.others.size(), 1u);  // obj_2 moved 5 mm: not reported
  EXPECT_EQ(r.others[0].name, "obj_3");
  EXPECT_EQ(r.moved.size(), 3u);    // obj_1, obj_3, goal
  EXPECT_EQ(changeLine(r), "obj_1: ended 0.04 m from its target (inside); GOAL MOVED 0.04 m; also moved: obj_3 0.17 m");
}

TEST(ChangeReport, OutsideTheDiscAndAStillGoal) {
  const auto before = state(1, {{"obj_1", {1.0, 0.0}}, {"goal", {1.5, 0.0}}}, "goal");
  const auto after = state(2, {{"obj_1", {1.0, 0.25}}, {"goal", {1.5, 0.001}}}, "goal");
  const ChangeReport r = changeReport(before, after, "push obj_1 to (1.0, 0.1)", "obj_1", 1.0, 0.1, 0.1);
  EXPECT_FALSE(r.pushed_inside);
  EXPECT_EQ(changeLine(r), "obj_1: ended 0.15 m from its target (OUTSIDE the 0.10 m disc); goal still; nothing else moved");
}

TEST(ChangeReport, ShownAfterTheOutcomeAndAStateUntilTheNextAction) {
  test::ConsoleFixture f;
  const grtc_msgs::world_state_t before = *f.model.world();
  ASSERT_TRUE(f.model.onCommand("push obj_2 1.487 -0.148")) << f.model.message();
  EXPECT_FALSE(f.model.lastChange()) << "nothing to report before the outcome";
  // The push moved obj_2 near its target and the goal by 5 cm.
  grtc_msgs::world_state_t after = before;
  after.state_id = before.state_id + 1;
  for (size_t i = 0; i < after.object_names.size(); ++i) {
    if (after.object_names[i] == "obj_2") after.object_poses[i][0] = 1.48, after.object_poses[i][1] = -0.15;
    if (after.object_names[i] == after.goal_object) after.object_poses[i][1] += 0.05;
  }
  f.model.onWorldState(after);
  EXPECT_FALSE(f.model.lastChange()) << "the outcome has not arrived";
  grtc_msgs::action_outcome_t o{};
  o.session_id = "s1";
  o.object = "obj_2";
  o.action = "push obj_2";
  o.success = true;
  f.model.onActionOutcome(o);
  const std::optional<ChangeReport> change = f.model.lastChange();
  ASSERT_TRUE(change);
  EXPECT_TRUE(change->pushed_inside);
  EXPECT_NEAR(change->goal.distance_m(), 0.05, 1e-9);

  const int cols = 100, rows = 30;
  const Screen s = renderScreen(f.model, cols, rows);
  const int change_row = rows - kStatusRows + 4;
  EXPECT_EQ(s.lines[change_row].find("changed: obj_2: ended"), 0u) << s.lines[change_row];
  EXPECT_NE(s.lines[change_row].find("GOAL MOVED 0.05 m"), std::string::npos) << s.lines[change_row];
  EXPECT_EQ(s.attrs[change_row][0], CellAttr::kAlert) << "the goal moved: the line stands out";
  // On the map: the goal's old position 'g', highlighted; obj_2's old one dimmed.
  bool goal_mark = false, dimmed = false;
  for (int r = 0; r < rows - kStatusRows; ++r)
    for (int c = 0; c < cols; ++c) {
      goal_mark = goal_mark || (s.lines[r][c] == 'g' && s.attrs[r][c] == CellAttr::kAlert);
      dimmed = dimmed || (s.lines[r][c] == '.' && s.attrs[r][c] == CellAttr::kDim);
    }
  EXPECT_TRUE(goal_mark);
  EXPECT_TRUE(dimmed);

  ASSERT_TRUE(f.model.onCommand("reach"));
  EXPECT_FALSE(f.model.lastChange()) << "the next action clears it";
}

// Inside or outside is judged against the radius the action was sent with,
// not the console's current one nor the paper's.
TEST(ChangeReport, InsideOrOutsideOfTheActionsOwnRadius) {
  test::ConsoleFixture f;
  const grtc_msgs::world_state_t before = *f.model.world();
  f.keys("[[[[[[");  // 0.04 m
  ASSERT_TRUE(f.model.onCommand("push obj_2 1.487 -0.148")) << f.model.message();
  ASSERT_DOUBLE_EQ(f.sent.back().target_radius, 0.04);
  f.keys("]]]]]]]]]]]]");  // the console's radius grows afterwards: 0.16 m
  grtc_msgs::world_state_t after = before;
  after.state_id = before.state_id + 1;
  for (size_t i = 0; i < after.object_names.size(); ++i)
    if (after.object_names[i] == "obj_2") after.object_poses[i][0] = 1.487 - 0.06, after.object_poses[i][1] = -0.148;
  f.model.onWorldState(after);
  grtc_msgs::action_outcome_t o{};
  o.session_id = "s1";
  o.object = "obj_2";
  o.action = "push obj_2";
  o.success = false;
  f.model.onActionOutcome(o);
  const std::optional<ChangeReport> change = f.model.lastChange();
  ASSERT_TRUE(change);
  EXPECT_NEAR(change->pushed_to_target_m, 0.06, 1e-9);
  EXPECT_DOUBLE_EQ(change->target_radius_m, 0.04);
  EXPECT_FALSE(change->pushed_inside);
  EXPECT_NE(changeLine(*change).find("OUTSIDE the 0.04 m disc"), std::string::npos) << changeLine(*change);
}

}  // namespace
}  // namespace grtc::console
