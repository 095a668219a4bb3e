// Table I rows (grtc-replay --table) from the logs of real sessions: the
// state server, two workers and a coordinator with the console source in one
// process on a shared memq:// bus (as in inprocess_system_test.cc), driven by
// actions published as the console publishes them. Two sessions on
// scenes/bench/scene_02.xml: a reach at once with T_overall 3 s (fails: the
// scene needs a push first), then the push of scenes/guidance/scene_02.jsonl
// and a reach (succeeds). Their logs, and a copy of the second cut before its
// final status (as a killed coordinator leaves it), go through the row and
// table code and through the real grtc-replay binary.
#include <gtest/gtest.h>
#include <lcm/lcm-cpp.hpp>
#include <unistd.h>

#include <array>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "grtc/common/errors.h"
#include "grtc/replay/session_replay.h"
#include "grtc/replay/session_table.h"
#include "grtc_msgs/action_t.hpp"
#include "system/inprocess_system.h"

namespace grtc {
namespace {

const std::string kSource = GRTC_SOURCE_DIR;
const std::string kScene = kSource + "/scenes/bench/scene_02.xml";

class SessionTableTest : public test::InProcessSystem {
 protected:
  void SetUp() override { startSystem(kScene, "grtc_session_table"); }

  void startSession(const std::string& id, double overall_s) {
    statuses_.clear();
    coordinator::CoordinatorConfig c;
    c.session.overall_time_s = overall_s;
    c.session.pushing_time_s = 10;
    c.session.seed = 1;
    c.source = "console";
    c.session_id = id;
    c.log_dir = dir_.string();
    c.min_workers = 2;
    c.system_wait_s = 10;
    startCoordinator(c, "coordinator-" + id);
  }

  bool guidanceFor(int action_index) const {
    for (const auto& s : statuses_)
      if (s.state == "guidance" && s.action_index == action_index) return true;
    return false;
  }

  /// As grtc-console sends an action once the session asks for it.
  void send(const std::string& session, int64_t id, bool reach, const std::string& object = "", double x = 0,
            double y = 0) {
    grtc_msgs::action_t a{};
    a.session_id = session;
    a.action_id = id;
    a.kind = reach ? grtc_msgs::action_t::KIND_REACH : grtc_msgs::action_t::KIND_PUSH;
    a.object = object;
    a.target_x = x;
    a.target_y = y;
    a.target_radius = reach ? 0.0 : 0.1;
    a.guidance_s = 0.1;
    ASSERT_TRUE(test_bus_->publish(msg::channel::kAction, a));
  }
};

/// Copies `from` to `to` up to (without) the first final session status.
void copyWithoutFinalStatus(const std::string& from, const std::string& to) {
  lcm::LogFile in(from, "r"), out(to, "w");
  ASSERT_TRUE(in.good() && out.good());
  while (const lcm::LogEvent* e = in.readNextEvent()) {
    if (e->channel == msg::channel::kSessionStatus) {
      grtc_msgs::session_status_t s{};
      if (s.decode(e->data, 0, e->datalen) > 0 && (s.state == "succeeded" || s.state == "failed")) break;
    }
    lcm::LogEvent copy = *e;
    ASSERT_EQ(out.writeEvent(&copy), 0);
  }
}

/// Runs a command, returns its exit code and stdout.
int runCommand(const std::string& command, std::string& out) {
  FILE* p = popen(command.c_str(), "r");
  if (!p) return -1;
  std::array<char, 4096> buf{};
  size_t n{};
  while ((n = fread(buf.data(), 1, buf.size(), p)) > 0) out.append(buf.data(), n);
  const int status = pclose(p);
  return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

TEST_F(SessionTableTest, RowsAndTableFromRealSessionLogs) {
  // 1. Reach at once, T_overall 3 s: the reach cannot be planned in time.
  startSession("table-fail", 3);
  ASSERT_TRUE(runUntil([&] { return guidanceFor(0); }, 15)) << "session 1 never asked for guidance";
  send("table-fail", 1, true);
  ASSERT_TRUE(runSession(20)) << "session 1 did not finish";
  const planner::SessionResult failed = coordinator_->result();
  ASSERT_FALSE(failed.success);
  const std::string failed_log = coordinator_->logPath();

  // 2. The recorded push, then the reach (T_overall 60 s).
  startSession("table-ok", 60);
  ASSERT_TRUE(runUntil([&] { return guidanceFor(0); }, 15)) << "session 2 never asked for guidance";
  send("table-ok", 1, false, "obj_2", 1.4870942336888464, -0.14836306608744465);
  ASSERT_TRUE(runUntil([&] { return guidanceFor(1) || coordinator_->finished(); }, 30));
  send("table-ok", 2, true);
  ASSERT_TRUE(runSession(40)) << "session 2 did not finish";
  const planner::SessionResult ok = coordinator_->result();
  ASSERT_TRUE(ok.success) << ok.failure_reason;
  const std::string ok_log = coordinator_->logPath();

  const std::string cut_log = (dir_ / "cut.lcmlog").string();
  copyWithoutFinalStatus(ok_log, cut_log);

  // Rows: the coordinator's own result is what the log's final status says.
  const replay::SessionRow r_fail = replay::sessionRow(replay::replayLog(failed_log));
  const replay::SessionRow r_ok = replay::sessionRow(replay::replayLog(ok_log));
  const replay::SessionRow r_cut = replay::sessionRow(replay::replayLog(cut_log));

  EXPECT_TRUE(r_fail.finished);
  EXPECT_FALSE(r_fail.success);
  EXPECT_EQ(r_fail.state, "failed");
  EXPECT_EQ(r_fail.failure_reason, failed.failure_reason);
  EXPECT_EQ(r_fail.failure_reason.rfind("reach:", 0), 0u) << r_fail.failure_reason;
  EXPECT_EQ(r_fail.proposed_actions, 0);
  EXPECT_EQ(r_fail.outcome_messages, 0);
  EXPECT_DOUBLE_EQ(r_fail.session_s, failed.total_time_s);
  EXPECT_DOUBLE_EQ(r_fail.budget_s, 3.0);

  EXPECT_TRUE(r_ok.finished);
  EXPECT_TRUE(r_ok.success);
  EXPECT_EQ(r_ok.session_id, "table-ok");
  EXPECT_EQ(r_ok.source, "console");
  EXPECT_EQ(r_ok.scene, "scene_02.xml");
  EXPECT_EQ(r_ok.proposed_actions, 1);
  EXPECT_EQ(r_ok.successful_actions, 1);
  EXPECT_EQ(r_ok.outcome_messages, 1);  // one GRTC_ACTION_OUTCOME per push
  EXPECT_EQ(r_ok.outcome_successes, 1);
  EXPECT_DOUBLE_EQ(r_ok.guidance_s, ok.guidance_time_s);
  EXPECT_GT(r_ok.guidance_s, 0.0);
  EXPECT_DOUBLE_EQ(r_ok.session_s, ok.total_time_s);
  EXPECT_GT(r_ok.session_s, r_ok.guidance_s);

  EXPECT_FALSE(r_cut.finished);
  EXPECT_NE(r_cut.unfinished_why.find("no final session status: last state '"), std::string::npos)
      << r_cut.unfinished_why;

  // The aggregate: the cut log is left out.
  const std::vector<replay::SessionRow> rows{r_fail, r_ok, r_cut};
  const auto groups = replay::groupRows(rows, replay::GroupBy::kSource);
  ASSERT_EQ(groups.size(), 1u);
  const replay::TableGroup& g = groups[0];
  EXPECT_EQ(g.key, "console");
  EXPECT_EQ(g.sessions, 2);
  EXPECT_EQ(g.successes, 1);
  EXPECT_DOUBLE_EQ(g.proposed.mean, 0.5);
  EXPECT_NEAR(g.proposed.sd, std::sqrt(0.5), 1e-12);
  EXPECT_DOUBLE_EQ(g.successful.mean, 0.5);
  EXPECT_DOUBLE_EQ(g.session_s.mean, 0.5 * (failed.total_time_s + ok.total_time_s));
  EXPECT_EQ(g.session_s_success.n, 1);
  EXPECT_DOUBLE_EQ(g.session_s_success.mean, ok.total_time_s);
  EXPECT_DOUBLE_EQ(g.guidance_s.mean, 0.5 * (failed.guidance_time_s + ok.guidance_time_s));
  const auto by_scene = replay::groupRows(rows, replay::GroupBy::kSceneSource);
  ASSERT_EQ(by_scene.size(), 1u);
  EXPECT_EQ(by_scene[0].key, "scene_02.xml / console");

  const std::string text = replay::tableText(rows, replay::GroupBy::kSource);
  EXPECT_NE(text.find("| console | 2 | 50 % (1) | 0.5 (0.7) | 0.5 (0.7) |"), std::string::npos) << text;
  EXPECT_NE(text.find(cut_log + ": no final session status"), std::string::npos) << text;
  const nlohmann::json j = replay::tableJson(rows, replay::GroupBy::kSource);
  EXPECT_EQ(j["sessions"].size(), 2u);
  EXPECT_EQ(j["unfinished"].size(), 1u);
  EXPECT_EQ(j["groups"][0]["successes"], 1);

  // The real tool on the same logs: exit 0 with a finished session, 1 with none, 2 for a missing file.
  const std::string exe = GRTC_REPLAY_EXE;
  std::string out;
  EXPECT_EQ(runCommand(exe + " --table --json " + failed_log + " " + ok_log + " " + cut_log, out), 0) << out;
  const nlohmann::json cli = nlohmann::json::parse(out);
  EXPECT_EQ(cli["groups"][0]["sessions"], 2);
  EXPECT_EQ(cli["groups"][0]["successes"], 1);
  EXPECT_DOUBLE_EQ(cli["groups"][0]["session_time_s"]["mean"].get<double>(), g.session_s.mean);
  out.clear();
  EXPECT_EQ(runCommand(exe + " --table " + cut_log, out), 1) << out;
  EXPECT_NE(out.find(cut_log + ": no final session status"), std::string::npos) << out;
  out.clear();
  EXPECT_EQ(runCommand(exe + " --table " + ok_log + " " + (dir_ / "missing.lcmlog").string() + " 2>&1", out), 2)
      << out;
  EXPECT_NE(out.find("missing.lcmlog: no such file"), std::string::npos) << out;
}

}  // namespace
}  // namespace grtc
