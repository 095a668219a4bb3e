// MapView: every object on the map, inside the given size, to scale.
#include <gtest/gtest.h>

#include <algorithm>

#include "console/console_fixture.h"
#include "grtc/console/map_view.h"

namespace grtc::console::test {
namespace {

std::string joined(const Screen& s) {
  std::string all;
  for (const auto& l : s.lines) all += l + "\n";
  return all;
}

/// The map rows only (above the status area).
std::string mapText(const Screen& s) {
  std::string all;
  for (size_t r = 0; r + kStatusRows < s.lines.size(); ++r) all += s.lines[r] + "\n";
  return all;
}

void expectSize(const Screen& s, int cols, int rows) {
  ASSERT_EQ(static_cast<int>(s.lines.size()), rows);
  ASSERT_EQ(static_cast<int>(s.attrs.size()), rows);
  for (int r = 0; r < rows; ++r) {
    EXPECT_EQ(static_cast<int>(s.lines[r].size()), cols) << "row " << r;
    EXPECT_EQ(static_cast<int>(s.attrs[r].size()), cols) << "row " << r;
  }
}

TEST(MapViewTest, EveryObjectIdOfScene02At80x24) {
  ConsoleFixture f;
  const Screen s = renderScreen(f.model, 80, 24);
  expectSize(s, 80, 24);
  const std::string map = mapText(s);
  const auto& ws = *f.model.world();
  ASSERT_EQ(ws.object_names.size(), 10u);
  // Each object's label exactly once among the map's object cells.
  for (const auto& name : ws.object_names) {
    const int n = ConsoleModel::objectNumber(name);
    int found = 0;
    for (size_t r = 0; r + kStatusRows < s.lines.size(); ++r)
      for (size_t c = 0; c < s.lines[r].size(); ++c) {
        const auto a = s.attrs[r][c];
        if ((a == CellAttr::kObject || a == CellAttr::kGoal || a == CellAttr::kSelected) &&
            s.lines[r][c] == '0' + n)
          ++found;
      }
    EXPECT_EQ(found, 1) << name << "\n" << map;
  }
  EXPECT_NE(map.find("G0"), std::string::npos) << "the goal is marked\n" << map;
  EXPECT_NE(map.find('#'), std::string::npos) << map;
  EXPECT_NE(map.find('@'), std::string::npos) << "the gripper\n" << map;
  std::cout << joined(s);
}

TEST(MapViewTest, KeepsWithinTheSize) {
  ConsoleFixture f;
  f.keys("2\n");  // choosing a target: disc and cursor drawn too
  for (auto [cols, rows] : {std::pair{80, 24}, std::pair{200, 60}, std::pair{20, 8}, std::pair{1, 1}}) {
    const Screen s = renderScreen(f.model, cols, rows);
    expectSize(s, cols, rows);
  }
  const Screen big = renderScreen(f.model, 200, 60);
  std::cout << joined(big);
}

// The disc drawn while a target is chosen has the radius pushes are sent
// with, and the input line says it.
TEST(MapViewTest, TheTargetDiscIsDrawnWithTheChosenRadius) {
  ConsoleFixture f;
  f.keys("2\n");
  auto discSpan = [&](const Screen& s) {  // columns between the leftmost and rightmost 'o'
    int lo = 1 << 30, hi = -1;
    for (size_t r = 0; r + kStatusRows < s.lines.size(); ++r)
      for (size_t c = 0; c < s.lines[r].size(); ++c)
        if (s.lines[r][c] == 'o' && s.attrs[r][c] == CellAttr::kDisc) lo = std::min(lo, int(c)), hi = std::max(hi, int(c));
    return hi - lo;
  };
  const int cols = 200, rows = 60;
  const MapGeometry g = mapGeometry(f.model, cols, rows);
  const Screen normal = renderScreen(f.model, cols, rows);
  EXPECT_NEAR(discSpan(normal) * g.m_per_col, 0.2, 2 * g.m_per_col);
  EXPECT_NE(normal.lines[rows - 1].find("disc r 0.10 m"), std::string::npos) << normal.lines[rows - 1];
  f.keys("[[[[[");
  const Screen small = renderScreen(f.model, cols, rows);
  EXPECT_NEAR(discSpan(small) * g.m_per_col, 0.1, 2 * g.m_per_col);
  EXPECT_NE(small.lines[rows - 1].find("disc r 0.05 m"), std::string::npos) << small.lines[rows - 1];
}

TEST(MapViewTest, ToScaleWithTallCells) {
  ConsoleFixture f;
  for (auto [cols, rows] : {std::pair{80, 24}, std::pair{200, 60}}) {
    const MapGeometry g = mapGeometry(f.model, cols, rows);
    ASSERT_TRUE(g.valid());
    EXPECT_DOUBLE_EQ(g.m_per_row, 2 * g.m_per_col);
    // The whole shelf interior is on the map.
    const auto& sh = f.scene->shelf();
    int c0, r0, c1, r1;
    g.toCell(sh.x_min, sh.y_max, c0, r0);
    g.toCell(sh.x_max, sh.y_min, c1, r1);
    EXPECT_GE(c0, 0);
    EXPECT_GE(r0, 0);
    EXPECT_LT(c1, cols);
    EXPECT_LT(r1, rows - kStatusRows);
    EXPECT_LT(c0, c1);  // x left -> right
    EXPECT_LT(r0, r1);  // y bottom -> top
    // toWorld is the inverse of toCell at cell centres.
    double x, y;
    g.toWorld(c0 + 3, r0 + 2, x, y);
    int c, r;
    g.toCell(x, y, c, r);
    EXPECT_EQ(c, c0 + 3);
    EXPECT_EQ(r, r0 + 2);
  }
}

TEST(MapViewTest, StatusAreaShowsTheSessionAndTheSuggestion) {
  ConsoleFixture f;
  grtc_msgs::action_t sug{};
  sug.session_id = "s1";
  sug.kind = grtc_msgs::action_t::KIND_PUSH;
  sug.object = "obj_2";
  sug.target_x = 1.487;
  sug.target_y = -0.148;
  f.model.onSuggestion(sug);
  f.model.onKey('s');
  const Screen s = renderScreen(f.model, 80, 24);
  const std::string all = joined(s);
  EXPECT_NE(all.find("session s1  guidance"), std::string::npos) << all;
  EXPECT_NE(mapText(s).find('S'), std::string::npos) << all;
  EXPECT_NE(all.find("suggestion: push obj_2"), std::string::npos) << all;
}

TEST(MapViewTest, RobotLineInTheStatusAreaAlertWhenEstopLatched) {
  ConsoleFixture f;
  const int cols = 80, rows = 24;
  const int robot_row = rows - kStatusRows + 3;  // after session, phase, workers
  EXPECT_EQ(renderScreen(f.model, cols, rows).lines[robot_row].find("robot: no bridge"), 0u);
  grtc_msgs::bridge_status_t b{};
  b.backend = "sim";
  b.state = grtc_msgs::bridge_status_t::STATE_ESTOP;
  b.session_id = "s1";
  f.model.onBridgeStatus(b);
  const Screen s = renderScreen(f.model, cols, rows);
  expectSize(s, cols, rows);
  EXPECT_EQ(s.lines[robot_row].find("robot: sim  E-STOP LATCHED"), 0u) << joined(s);
  EXPECT_EQ(s.attrs[robot_row][0], CellAttr::kAlert);
  EXPECT_EQ(s.lines[robot_row + 1].find("changed: "), 0u) << "what the last action changed follows";
  EXPECT_EQ(s.lines[robot_row + 2].find("> "), 0u) << "then the message line";
  // Reset: an ordinary status line again.
  b.state = grtc_msgs::bridge_status_t::STATE_IDLE;
  f.model.onBridgeStatus(b);
  EXPECT_EQ(renderScreen(f.model, cols, rows).attrs[robot_row][0], CellAttr::kStatus);
}

TEST(MapViewTest, WaitingWithoutAScene) {
  ConsoleModel m({}, {});
  const Screen s = renderScreen(m, 80, 24);
  expectSize(s, 80, 24);
  EXPECT_NE(s.lines[0].find("waiting for the scene"), std::string::npos);
}

}  // namespace
}  // namespace grtc::console::test
