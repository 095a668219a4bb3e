// ConsoleModel without a terminal: what it sends for keys and commands, and
// that invalid input sends nothing.
#include <gtest/gtest.h>

#include <filesystem>

#include "console/console_fixture.h"

namespace grtc::console::test {
namespace {

TEST(ConsoleModelTest, PushCommandSendsTheAction) {
  ConsoleFixture f;
  f.clock_s += 2.5;  // 2.5 s since the session asked for guidance
  ASSERT_TRUE(f.model.onCommand("push obj_2 1.487 -0.148")) << f.model.message();
  ASSERT_EQ(f.sent.size(), 1u);
  const auto& a = f.sent[0];
  EXPECT_EQ(a.kind, grtc_msgs::action_t::KIND_PUSH);
  EXPECT_EQ(a.object, "obj_2");
  EXPECT_DOUBLE_EQ(a.target_x, 1.487);
  EXPECT_DOUBLE_EQ(a.target_y, -0.148);
  EXPECT_EQ(a.session_id, "s1");
  EXPECT_EQ(a.action_id, 1);
  EXPECT_DOUBLE_EQ(a.guidance_s, 2.5);
  EXPECT_FALSE(f.model.awaitingGuidance());
}

TEST(ConsoleModelTest, ActionIdsIncreaseAndGuidanceRestartsPerAction) {
  ConsoleFixture f;
  f.clock_s += 1.0;
  ASSERT_TRUE(f.model.onCommand("push obj_2 1.487 -0.148"));
  f.status("push", 0);
  f.clock_s += 5.0;
  f.status("guidance", 1);  // the next action: its guidance clock starts now
  EXPECT_TRUE(f.model.awaitingGuidance());
  f.clock_s += 0.75;
  ASSERT_TRUE(f.model.onCommand("reach"));
  ASSERT_EQ(f.sent.size(), 2u);
  EXPECT_EQ(f.sent[1].kind, grtc_msgs::action_t::KIND_REACH);
  EXPECT_EQ(f.sent[1].action_id, 2);
  EXPECT_DOUBLE_EQ(f.sent[1].guidance_s, 0.75);
  // A repeated guidance status does not restart the clock.
  f.status("guidance", 1);
  f.clock_s += 1.0;
  f.model.onKey('r');
  ASSERT_EQ(f.sent.size(), 3u);
  EXPECT_EQ(f.sent[2].action_id, 3);
  EXPECT_DOUBLE_EQ(f.sent[2].guidance_s, 1.75);
}

TEST(ConsoleModelTest, InvalidInputSendsNothing) {
  ConsoleFixture f;
  const std::vector<std::pair<std::string, std::string>> cases = {
      {"push obj_99 1.5 0.0", "unknown object"},
      {"push obj_0 1.5 0.0", "goal"},
      {"push obj_2 2.5 0.0", "shelf"},
      {"push obj_2 1.5 -0.9", "shelf"},
      {"push obj_2 abc 0.0", "not a number"},
      {"push obj_2 1.5 nan", "not a number"},
      {"push obj_2 1.5", "usage"},
      {"abc", "unknown command"},
      {"reach now", "usage"},
      {"accept", "no suggestion"},
  };
  for (const auto& [line, why] : cases) {
    EXPECT_FALSE(f.model.onCommand(line)) << line;
    EXPECT_NE(f.model.message().find(why), std::string::npos) << line << " -> " << f.model.message();
  }
  EXPECT_TRUE(f.sent.empty());
  // Keys: the goal cannot be chosen for a push, digits of no object select nothing.
  f.keys("0\n");
  EXPECT_EQ(f.model.mode(), ConsoleModel::Mode::kBrowse);
  EXPECT_NE(f.model.message().find("goal"), std::string::npos) << f.model.message();
  EXPECT_TRUE(f.sent.empty());
}

TEST(ConsoleModelTest, NothingIsSentBeforeTheWorldState) {
  std::vector<grtc_msgs::action_t> sent;
  ConsoleModel m([&](const grtc_msgs::action_t& a) { sent.push_back(a); }, {});
  EXPECT_FALSE(m.onCommand("reach"));
  EXPECT_FALSE(m.onCommand("push obj_2 1.5 0.0"));
  EXPECT_TRUE(sent.empty());
}

TEST(ConsoleModelTest, KeysChooseObjectAndTarget) {
  ConsoleFixture f;
  f.keys("2");
  EXPECT_EQ(f.model.selected(), "obj_2");
  const double x0 = f.model.cursorX(), y0 = f.model.cursorY();
  f.model.onKey(key::kEnter);  // choose obj_2: the cursor places its target
  ASSERT_EQ(f.model.mode(), ConsoleModel::Mode::kTarget);
  f.model.onKey(key::kRight);                                 // +1 cm x
  f.model.onKey('K');                                         // +5 cm y
  for (int i = 0; i < 3; ++i) f.model.onKey(key::kDown);      // -3 cm y
  EXPECT_NEAR(f.model.cursorX(), x0 + 0.01, 1e-9);
  EXPECT_NEAR(f.model.cursorY(), y0 + 0.02, 1e-9);
  EXPECT_TRUE(f.sent.empty());
  f.model.onKey(key::kEnter);
  ASSERT_EQ(f.sent.size(), 1u) << f.model.message();
  EXPECT_EQ(f.sent[0].object, "obj_2");
  EXPECT_NEAR(f.sent[0].target_x, x0 + 0.01, 1e-9);
  EXPECT_NEAR(f.sent[0].target_y, y0 + 0.02, 1e-9);
  EXPECT_EQ(f.model.mode(), ConsoleModel::Mode::kBrowse);
}

TEST(ConsoleModelTest, BracketsResizeTheTargetDiscAndThePushCarriesIt) {
  ConsoleFixture f;
  EXPECT_DOUBLE_EQ(f.model.targetRadius(), 0.1) << "the paper's d = 0.2 m";
  ASSERT_TRUE(f.model.onCommand("push obj_2 1.487 -0.148")) << f.model.message();
  EXPECT_DOUBLE_EQ(f.sent.back().target_radius, 0.1);
  EXPECT_NE(f.model.message().find("within 0.10 m"), std::string::npos) << f.model.message();
  // ']' twice, '[' once: 0.11 m, on the keys' path as on the command line.
  f.keys("]][");
  EXPECT_NEAR(f.model.targetRadius(), 0.11, 1e-12);
  EXPECT_EQ(f.model.message(), "target disc radius 0.11 m");
  f.keys("2\n");  // obj_2 chosen; its target placed as in KeysChooseObjectAndTarget, the disc grown meanwhile
  f.model.onKey(key::kRight);
  f.model.onKey('K');
  f.keys("]");
  for (int i = 0; i < 3; ++i) f.model.onKey(key::kDown);
  f.model.onKey(key::kEnter);
  ASSERT_EQ(f.sent.size(), 2u) << f.model.message();
  EXPECT_NEAR(f.sent.back().target_radius, 0.12, 1e-12);
  // Bounded: 0.02 .. 0.3 m, and the message says so at a bound.
  for (int i = 0; i < 30; ++i) f.model.onKey('[');
  EXPECT_NEAR(f.model.targetRadius(), 0.02, 1e-12);
  EXPECT_EQ(f.model.message(), "target disc radius 0.02 m (limits 0.02..0.30 m)");
  for (int i = 0; i < 40; ++i) f.model.onKey(']');
  EXPECT_NEAR(f.model.targetRadius(), 0.3, 1e-12);
  // A typed radius is that push's own; the console's stays.
  ASSERT_TRUE(f.model.onCommand("push obj_2 1.487 -0.148 0.05")) << f.model.message();
  EXPECT_DOUBLE_EQ(f.sent.back().target_radius, 0.05);
  EXPECT_NEAR(f.model.targetRadius(), 0.3, 1e-12);
  const size_t sent = f.sent.size();
  EXPECT_FALSE(f.model.onCommand("push obj_2 1.487 -0.148 0.5"));
  EXPECT_NE(f.model.message().find("target radius 0.5 m not in 0.02..0.3 m"), std::string::npos) << f.model.message();
  EXPECT_FALSE(f.model.onCommand("push obj_2 1.487 -0.148 wide"));
  EXPECT_NE(f.model.message().find("RADIUS 'wide' is not a number"), std::string::npos) << f.model.message();
  EXPECT_EQ(f.sent.size(), sent);
}

TEST(ConsoleModelTest, TargetOutsideTheShelfByKeysSendsNothing) {
  ConsoleFixture f;
  f.keys("7\n");  // obj_7 is near the right wall (y = -0.268)
  ASSERT_EQ(f.model.mode(), ConsoleModel::Mode::kTarget);
  for (int i = 0; i < 4; ++i) f.model.onKey('J');  // 20 cm towards -y: out of the shelf
  f.model.onKey(key::kEnter);
  EXPECT_TRUE(f.sent.empty());
  EXPECT_NE(f.model.message().find("rejected"), std::string::npos) << f.model.message();
  EXPECT_EQ(f.model.mode(), ConsoleModel::Mode::kTarget);  // still choosing
  f.model.onKey(key::kEsc);
  EXPECT_EQ(f.model.mode(), ConsoleModel::Mode::kBrowse);
  EXPECT_TRUE(f.model.selected().empty());
}

TEST(ConsoleModelTest, TabSkipsTheGoal) {
  ConsoleFixture f;
  for (int i = 0; i < 20; ++i) {
    f.model.onKey(key::kTab);
    EXPECT_NE(f.model.selected(), "obj_0");
    EXPECT_FALSE(f.model.selected().empty());
  }
}

// obj_3 sits near the back wall: pushing it to the front means approaching
// from behind it, which no approach pose can (the approach problem's checks).
TEST(ConsoleModelTest, PushNoApproachStateCanStartIsRefusedWithTheReason) {
  ConsoleFixture f;
  EXPECT_FALSE(f.model.onCommand("push obj_3 1.6 0.1"));
  EXPECT_TRUE(f.sent.empty());
  EXPECT_NE(f.model.message().find("obj_3 cannot be approached for that target"), std::string::npos) << f.model.message();
  EXPECT_NE(f.model.message().find("beyond a wall"), std::string::npos) << f.model.message();
}

TEST(ConsoleModelTest, CommandLineByKeys) {
  ConsoleFixture f;
  f.keys(":push obj_2 1.487x");
  f.model.onKey(key::kBackspace);
  f.keys(" -0.148\n");
  ASSERT_EQ(f.sent.size(), 1u) << f.model.message();
  EXPECT_EQ(f.sent[0].object, "obj_2");
  EXPECT_DOUBLE_EQ(f.sent[0].target_x, 1.487);
  EXPECT_DOUBLE_EQ(f.sent[0].target_y, -0.148);
  f.keys(":reach");
  f.model.onKey(key::kEsc);  // abandoned
  EXPECT_EQ(f.sent.size(), 1u);
}

TEST(ConsoleModelTest, ClickSelectsThenPlacesTarget) {
  ConsoleFixture f;
  f.model.onClick(1.4469 + 0.01, 0.0485, 0.0);  // on obj_2
  ASSERT_EQ(f.model.mode(), ConsoleModel::Mode::kTarget);
  EXPECT_EQ(f.model.selected(), "obj_2");
  f.model.onClick(1.40, -0.05, 0.0);
  f.model.onKey(key::kEnter);
  ASSERT_EQ(f.sent.size(), 1u) << f.model.message();
  EXPECT_DOUBLE_EQ(f.sent[0].target_x, 1.40);
  EXPECT_DOUBLE_EQ(f.sent[0].target_y, -0.05);
}

TEST(ConsoleModelTest, SuggestAndAcceptSendTheSuggestion) {
  ConsoleFixture f;
  EXPECT_FALSE(f.model.onCommand("suggest"));
  grtc_msgs::action_t s{};
  s.session_id = "s1";
  s.action_id = 41;
  s.kind = grtc_msgs::action_t::KIND_PUSH;
  s.object = "obj_2";
  s.target_x = 1.487;
  s.target_y = -0.148;
  s.target_radius = 0.07;  // the session's d/2, whatever the console's disc
  s.reason = "obj_2 and obj_7 block the straight reach; obj_2 first";
  f.model.onSuggestion(s);
  EXPECT_FALSE(f.model.onCommand("accept"));  // not shown yet
  EXPECT_TRUE(f.sent.empty());
  f.model.onKey('s');
  EXPECT_TRUE(f.model.suggestionShown());
  EXPECT_NE(f.model.message().find("because obj_2 and obj_7 block the straight reach"), std::string::npos)
      << f.model.message();
  f.model.onKey('a');
  ASSERT_EQ(f.sent.size(), 1u) << f.model.message();
  EXPECT_EQ(f.sent[0].object, "obj_2");
  EXPECT_DOUBLE_EQ(f.sent[0].target_x, 1.487);
  EXPECT_DOUBLE_EQ(f.sent[0].target_radius, 0.07);
  EXPECT_EQ(f.sent[0].action_id, 1);  // the console's own ids, not the coordinator's
  EXPECT_EQ(f.sent[0].session_id, "s1");
  // A suggestion for another session is ignored.
  s.session_id = "other";
  s.object = "obj_3";
  f.model.onSuggestion(s);
  ASSERT_TRUE(f.model.onCommand("suggest"));
  EXPECT_NE(f.model.message().find("obj_2"), std::string::npos);
}

TEST(ConsoleModelTest, CancelCallsTheCancelSinkOnly) {
  ConsoleFixture f;
  f.model.onKey('c');
  ASSERT_EQ(f.cancels.size(), 1u);
  EXPECT_EQ(f.cancels[0], "s1");
  EXPECT_TRUE(f.sent.empty());
}

TEST(ConsoleModelTest, FollowsOnlyTheGivenSession) {
  std::vector<grtc_msgs::action_t> sent;
  ConsoleOptions opt;
  opt.session_id = "mine";
  ConsoleModel m([&](const grtc_msgs::action_t& a) { sent.push_back(a); }, {}, opt);
  grtc_msgs::session_status_t st{};
  st.session_id = "theirs";
  st.state = "guidance";
  m.onSessionStatus(st);
  EXPECT_FALSE(m.status().has_value());
  EXPECT_EQ(m.sessionId(), "mine");
}

TEST(ConsoleModelTest, SnapWritesPicturesAndRejectsOtherExtensions) {
  ConsoleFixture f;
  const auto dir = std::filesystem::temp_directory_path() / "grtc_console_snap_test";
  std::filesystem::create_directories(dir);
  const std::string png = (dir / "state.png").string(), svg = (dir / "state.svg").string();
  std::filesystem::remove(png);
  ASSERT_TRUE(f.model.onCommand("snap " + png)) << f.model.message();
  ASSERT_TRUE(f.model.onCommand("snap " + svg)) << f.model.message();
  EXPECT_GT(std::filesystem::file_size(png), 1000u);
  EXPECT_GT(std::filesystem::file_size(svg), 1000u);
  EXPECT_FALSE(f.model.onCommand("snap " + (dir / "state.jpg").string()));
  EXPECT_TRUE(f.sent.empty());
}

TEST(ConsoleModelTest, SnapIn3dWritesMujocosViewAndRejectsAnUnknownView) {
  ConsoleFixture f;
  const auto dir = std::filesystem::temp_directory_path() / "grtc_console_snap_test";
  std::filesystem::create_directories(dir);
  const std::string png = (dir / "state_3d.png").string();
  std::filesystem::remove(png);
  ASSERT_TRUE(f.model.onCommand("snap " + png + " 3d")) << f.model.message();
  EXPECT_GT(std::filesystem::file_size(png), 10000u);
  EXPECT_FALSE(f.model.onCommand("snap " + png + " side"));
  EXPECT_EQ(f.model.message(), "rejected: snap: view 'side' is top or 3d");
  EXPECT_FALSE(f.model.onCommand("snap " + (dir / "state_3d.svg").string() + " 3d"));
}

TEST(ConsoleModelTest, QuitAndHelp) {
  ConsoleFixture f;
  f.model.onKey('?');
  EXPECT_TRUE(f.model.helpShown());
  f.model.onKey('x');
  EXPECT_FALSE(f.model.helpShown());
  EXPECT_FALSE(f.model.quitRequested());
  f.model.onKey('q');
  EXPECT_TRUE(f.model.quitRequested());
}

// The result of each action is shown, a failure asks for another action;
// outcomes of other sessions are ignored.
TEST(ConsoleModelTest, ActionOutcomeIsShown) {
  ConsoleFixture f;
  grtc_msgs::action_outcome_t o{};
  o.session_id = "s1";
  o.action_index = 0;
  o.action = "push obj_2 to (1.487, -0.148)";
  o.object = "obj_2";
  o.success = false;
  o.failed_phase = "push";
  o.reason = "timeout";
  f.model.onActionOutcome(o);
  EXPECT_EQ(f.model.lastOutcome(), "action 0 (push obj_2 to (1.487, -0.148)): failed in push: timeout");
  EXPECT_NE(f.model.message().find("give another action"), std::string::npos) << f.model.message();
  o.session_id = "other";
  o.success = true;
  f.model.onActionOutcome(o);
  EXPECT_NE(f.model.lastOutcome().find("timeout"), std::string::npos) << "another session's outcome was shown";
  EXPECT_TRUE(f.sent.empty());
}


// Mixed initiative: edit the suggestion (its object and target preset), move
// the target, send it.
TEST(ConsoleModelTest, EditedSuggestionSendsTheMovedTarget) {
  ConsoleFixture f;
  grtc_msgs::action_t s{};
  s.session_id = "s1";
  s.action_id = 7;
  s.kind = grtc_msgs::action_t::KIND_PUSH;
  s.object = "obj_2";
  s.target_x = 1.487;
  s.target_y = -0.148;
  f.model.onSuggestion(s);
  f.model.onKey('e');
  EXPECT_TRUE(f.sent.empty()) << "edit needs the suggestion shown first";
  f.model.onKey('s');
  f.model.onKey('e');
  ASSERT_EQ(f.model.mode(), ConsoleModel::Mode::kTarget) << f.model.message();
  EXPECT_EQ(f.model.selected(), "obj_2");
  f.model.onKey(key::kRight);  // +x by one 1 cm step
  f.model.onKey(key::kEnter);
  ASSERT_EQ(f.sent.size(), 1u) << f.model.message();
  EXPECT_EQ(f.sent[0].object, "obj_2");
  EXPECT_NEAR(f.sent[0].target_x, 1.497, 1e-9);
  EXPECT_DOUBLE_EQ(f.sent[0].target_y, -0.148);
}
}  // namespace
}  // namespace grtc::console::test

namespace grtc::console::test {
namespace {

TEST(ConsoleModelTest, BangEngagesTheEstopAndTheCommandResetsIt) {
  ConsoleFixture f;
  std::vector<bool> estops;
  EXPECT_FALSE(f.model.estop(true)) << "an e-stop without a sink must say so, not pretend";
  f.model.setEstopSink([&](bool engage) { estops.push_back(engage); });
  f.model.onKey('!');
  ASSERT_EQ(estops, std::vector<bool>{true});
  EXPECT_NE(f.model.message().find("E-STOP"), std::string::npos) << f.model.message();
  EXPECT_TRUE(f.model.onCommand("estop reset")) << f.model.message();
  EXPECT_FALSE(f.model.onCommand("estop now"));
  EXPECT_EQ(estops, (std::vector<bool>{true, false}));
  EXPECT_TRUE(f.sent.empty()) << "an e-stop is not an action";
}

// ---- the robot line (GRTC_BRIDGE_STATUS) ----

constexpr size_t kWide = 200;  // room for every field

/// A status as grtc-bridge publishes it: the fixture's session s1, idle.
grtc_msgs::bridge_status_t bridgeStatus(int8_t state = grtc_msgs::bridge_status_t::STATE_IDLE) {
  grtc_msgs::bridge_status_t b{};
  b.backend = "sim";
  b.state = state;
  b.session_id = "s1";
  return b;
}

/// Executing s1's third plan, 12 of 40 controls done.
grtc_msgs::bridge_status_t executing() {
  auto b = bridgeStatus(grtc_msgs::bridge_status_t::STATE_EXECUTING);
  b.exec_id = "s1/e3";
  b.controls_done = 12;
  b.controls_total = 40;
  b.twist[0] = 0.05;
  b.twist[1] = -0.0004;  // must not show as -0.00
  b.twist[2] = 0.0;
  b.deviation_m = 0.0123;
  b.executed = 2;
  return b;
}

TEST(ConsoleModelTest, RobotLineWithoutABridge) {
  ConsoleFixture f;
  EXPECT_FALSE(f.model.bridgeStatus().has_value());
  EXPECT_EQ(f.model.robotLine(f.clock_s, kWide), "robot: no bridge");
  EXPECT_FALSE(f.model.robotAlert(f.clock_s)) << "no bridge is a setup without a robot, not an alarm";
  f.clock_s += 60;  // never seen is not "silent"
  EXPECT_EQ(f.model.robotLine(f.clock_s, kWide), "robot: no bridge");
}

TEST(ConsoleModelTest, RobotLineIdle) {
  ConsoleFixture f;
  auto b = bridgeStatus();
  b.executed = 3;
  f.model.onBridgeStatus(b);
  EXPECT_EQ(f.model.robotLine(f.clock_s, kWide), "robot: sim  IDLE  executed 3 refused 0");
  EXPECT_FALSE(f.model.robotAlert(f.clock_s));
}

TEST(ConsoleModelTest, RobotLineExecutingShowsProgressTwistAndDeviation) {
  ConsoleFixture f;
  f.model.onBridgeStatus(executing());
  EXPECT_EQ(f.model.robotLine(f.clock_s, kWide),
            "robot: sim  EXECUTING  exec e3 12/40  twist (0.05, 0.00, 0.00)  dev 0.012 m  executed 2 refused 0");
  // The next heartbeat replaces it.
  auto later = executing();
  later.controls_done = 13;
  f.model.onBridgeStatus(later);
  EXPECT_NE(f.model.robotLine(f.clock_s, kWide).find("exec e3 13/40"), std::string::npos);
  EXPECT_FALSE(f.model.robotAlert(f.clock_s));
}

TEST(ConsoleModelTest, RobotLineEstopLatchedIsAnAlert) {
  ConsoleFixture f;
  auto b = bridgeStatus(grtc_msgs::bridge_status_t::STATE_ESTOP);
  b.executed = 1;
  f.model.onBridgeStatus(b);
  EXPECT_EQ(f.model.robotLine(f.clock_s, kWide),
            "robot: sim  E-STOP LATCHED (':estop reset' releases it)  executed 1 refused 0");
  EXPECT_TRUE(f.model.robotAlert(f.clock_s));
  // Released: no longer an alert.
  f.model.onBridgeStatus(bridgeStatus());
  EXPECT_FALSE(f.model.robotAlert(f.clock_s));
}

TEST(ConsoleModelTest, RobotLineSaysSilentAfterTheWatchdogPeriod) {
  ConsoleFixture f;
  f.model.onBridgeStatus(executing());
  f.clock_s += 1.4;  // under 1.5 s: still the status
  EXPECT_NE(f.model.robotLine(f.clock_s, kWide).find("EXECUTING  exec e3"), std::string::npos);
  EXPECT_FALSE(f.model.robotAlert(f.clock_s));
  f.clock_s += 0.2;  // 1.6 s
  EXPECT_EQ(f.model.robotLine(f.clock_s, kWide), "robot: bridge silent 2 s (last seen: sim EXECUTING)");
  EXPECT_TRUE(f.model.robotAlert(f.clock_s));
  f.clock_s += 10;
  EXPECT_EQ(f.model.robotLine(f.clock_s, kWide), "robot: bridge silent 12 s (last seen: sim EXECUTING)");
  // A heartbeat again: back to the status.
  f.model.onBridgeStatus(bridgeStatus());
  EXPECT_EQ(f.model.robotLine(f.clock_s, kWide), "robot: sim  IDLE  executed 0 refused 0");
  EXPECT_FALSE(f.model.robotAlert(f.clock_s));
}

TEST(ConsoleModelTest, RobotLineShowsTheLastRefusal) {
  ConsoleFixture f;
  auto b = bridgeStatus();
  b.executed = 3;
  b.refused = 1;
  b.last_refusal = "s1/e4: stale_start";
  f.model.onBridgeStatus(b);
  EXPECT_EQ(f.model.robotLine(f.clock_s, kWide), "robot: sim  IDLE  executed 3 refused 1 (last: e4: stale_start)");
  // Another session's refused request keeps its session: it says whose it was.
  b.refused = 2;
  b.last_refusal = "s9/e1: other_session";
  f.model.onBridgeStatus(b);
  EXPECT_NE(f.model.robotLine(f.clock_s, kWide).find("refused 2 (last: s9/e1: other_session)"), std::string::npos);
}

TEST(ConsoleModelTest, RobotLineOfAnotherSessionStillShowsAndSaysSo) {
  ConsoleFixture f;  // follows s1
  auto b = executing();
  b.session_id = "s2";
  b.exec_id = "s2/e1";
  f.model.onBridgeStatus(b);
  ASSERT_TRUE(f.model.bridgeStatus().has_value());
  EXPECT_EQ(f.model.robotLine(f.clock_s, kWide),
            "robot: sim  EXECUTING  other session s2  exec e1 12/40  twist (0.05, 0.00, 0.00)  dev 0.012 m  "
            "executed 2 refused 0");
  // Also when the console follows a session given on the command line.
  ConsoleOptions opt;
  opt.session_id = "mine";
  double clock_s = 5;
  ConsoleModel pinned({}, {}, opt, [&] { return clock_s; });
  pinned.onBridgeStatus(b);
  EXPECT_NE(pinned.robotLine(clock_s, kWide).find("other session s2"), std::string::npos);
  // A bridge that has no session yet is nobody's.
  auto fresh = bridgeStatus();
  fresh.session_id = "";
  f.model.onBridgeStatus(fresh);
  EXPECT_EQ(f.model.robotLine(f.clock_s, kWide), "robot: sim  IDLE  executed 0 refused 0");
}

TEST(ConsoleModelTest, RobotLineFitsTheWidth) {
  ConsoleFixture f;
  auto b = executing();
  b.refused = 1;
  b.last_refusal = "s1/e2: twist_limit";
  f.model.onBridgeStatus(b);
  // 80 columns: whole fields go, least important first (refusal, counters); the progress stays.
  EXPECT_EQ(f.model.robotLine(f.clock_s, 80),
            "robot: sim  EXECUTING  exec e3 12/40  twist (0.05, 0.00, 0.00)  dev 0.012 m");
  EXPECT_EQ(f.model.robotLine(f.clock_s, 50), "robot: sim  EXECUTING  exec e3 12/40  dev 0.012 m");
  // Narrower than the essentials: cut, and marked as cut.
  const std::string narrow = f.model.robotLine(f.clock_s, 16);
  EXPECT_EQ(narrow, "robot: sim  E...");
  for (size_t cols : {0, 1, 3, 4, 20, 33, 79}) EXPECT_LE(f.model.robotLine(f.clock_s, cols).size(), cols) << cols;
  // The e-stop's state survives where its hint does not.
  f.model.onBridgeStatus(bridgeStatus(grtc_msgs::bridge_status_t::STATE_ESTOP));
  EXPECT_EQ(f.model.robotLine(f.clock_s, 40), "robot: sim  E-STOP LATCHED");
}

}  // namespace
}  // namespace grtc::console::test
