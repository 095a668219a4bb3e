// Our runs in OMPL's benchmark log format, line by line against what
// ompl_benchmark_statistics parses (the header lines it requires, one planner
// per approach in the harness's order, runs by index, a missing value as an
// empty cell). tests/bench/ompl_log_db_test.sh feeds real logs to the tool.
#include <gtest/gtest.h>

#include <sstream>
#include <string>
#include <vector>

#include "ompl_log.h"

namespace grtc::bench {
namespace {

nlohmann::json record(const std::string& approach, int run, bool success, double t) {
  return {{"scene_set", "bench"}, {"scene", "scene_02"}, {"approach", approach}, {"run", run},
          {"success", success},   {"planning_time_s", t},  {"time_limit_s", 60.0},  {"push_time_limit_s", 10.0},
          {"seed", 1},            {"wall_time_s", t + 0.5}, {"proposed_actions", nullptr}, {"propagations", 1200}};
}

std::vector<std::string> lines(const std::string& text) {
  std::vector<std::string> out;
  std::istringstream in(text);
  for (std::string l; std::getline(in, l);) out.push_back(l);
  return out;
}

TEST(OmplLog, HeaderPlannersAndRunsInTheToolsFormat) {
  const std::vector<nlohmann::json> records = {record("kpiece", 1, false, 60.0), record("grtc-heuristic", 0, true, 4.25),
                                               record("kpiece", 0, true, 7.5)};
  const std::vector<std::string> l = lines(omplLogText("bench/scene_02", records, "lab host", "2026-12-18 22:00:00 UTC"));
  ASSERT_GT(l.size(), 30u);
  EXPECT_EQ(l[0], "GRTC version 1");
  EXPECT_EQ(l[1], "Experiment bench/scene_02");
  EXPECT_EQ(l[2], "0 experiment properties");
  EXPECT_EQ(l[3], "Running on lab_host");  // one token: the tool takes the last
  EXPECT_EQ(l[4], "Starting at 2026-12-18 22:00:00 UTC");
  EXPECT_EQ(l[5], "<<<|");
  EXPECT_EQ(l[7], "|>>>");
  EXPECT_EQ(l[8], "1 is the random seed");
  EXPECT_EQ(l[9], "60 seconds per run");
  EXPECT_EQ(l[10], "0 MB per run");
  EXPECT_EQ(l[11], "2 runs per planner");
  EXPECT_EQ(l[12], "73.25 seconds spent to collect the data");  // the wall times
  EXPECT_EQ(l[13], "0 enum types");
  EXPECT_EQ(l[14], "2 planners");
  // kpiece before grtc-heuristic: the harness's approach order.
  EXPECT_EQ(l[15], "kpiece");
  EXPECT_EQ(l[16], "2 common properties");
  EXPECT_EQ(l[19], "8 properties for each run");
  EXPECT_EQ(l[20], "time REAL");
  EXPECT_EQ(l[21], "solved BOOLEAN");
  EXPECT_EQ(l[28], "2 runs");
  EXPECT_EQ(l[29], "7.5; 1; 8; ; ; ; 1200; 0; ");   // run 0 first; nulls and missing fields empty
  EXPECT_EQ(l[30], "60; 0; 60.5; ; ; ; 1200; 1; ");
  EXPECT_EQ(l[31], ".");
  EXPECT_EQ(l[32], "grtc-heuristic");
  EXPECT_EQ(l.back(), ".");
}

}  // namespace
}  // namespace grtc::bench
