// The experiment harness: the report's statistics against a hand-computed
// example, the results file's repair rules, the approach registry, option
// checks, and resuming a real (tiny) experiment run through child processes.
#include <fmt/format.h>
#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <set>
#include <sstream>

#include "approaches.h"
#include "figure.h"
#include "grtc/common/errors.h"
#include "harness_report.h"
#include "harness_run.h"
#include "results_file.h"

namespace grtc::bench {
namespace {
namespace fs = std::filesystem;

// A fresh directory per test, removed afterwards.
class TempDir {
 public:
  TempDir() {
    const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
    path_ = fs::temp_directory_path() / ("grtc_harness_" + std::to_string(::getpid()) + "_" + info->name());
    fs::remove_all(path_);
    fs::create_directories(path_);
  }
  ~TempDir() { fs::remove_all(path_); }
  const fs::path& path() const { return path_; }

 private:
  fs::path path_;
};

std::string readText(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

void writeText(const fs::path& p, const std::string& text) { std::ofstream(p, std::ios::binary) << text; }

std::vector<std::string> lines(const std::string& text) {
  std::vector<std::string> out;
  std::istringstream in(text);
  for (std::string l; std::getline(in, l);) out.push_back(l);
  return out;
}

// ---------------------------------------------------------------- statistics

TEST(StudentT, TableAndExpansion) {
  EXPECT_NEAR(studentT975(1), 12.706, 1e-3);
  EXPECT_NEAR(studentT975(2), 4.303, 1e-3);  // the value the report example below uses
  EXPECT_NEAR(studentT975(9), 2.262, 1e-3);
  // Beyond the table (reference values by numerical integration of the t density).
  EXPECT_NEAR(studentT975(40), 2.021075390, 1e-6);
  EXPECT_NEAR(studentT975(60), 2.000297822, 1e-6);
  EXPECT_NEAR(studentT975(120), 1.979930405, 1e-6);
  EXPECT_TRUE(std::isnan(studentT975(0)));
}

TEST(SampleStats, MeanSdAndCi) {
  const SampleStats s = sampleStats({20, 30, 40});
  EXPECT_EQ(s.n, 3);
  EXPECT_DOUBLE_EQ(s.mean, 30.0);
  EXPECT_DOUBLE_EQ(s.sd, 10.0);  // sqrt((100 + 0 + 100) / 2)
  // t = 4.303 to three decimals, so the half-width is known to 5e-4 * sd / sqrt(n).
  EXPECT_NEAR(s.ci95, 4.303 * 10.0 / std::sqrt(3.0), 5e-4 * 10.0 / std::sqrt(3.0));
  const SampleStats one = sampleStats({5});
  EXPECT_DOUBLE_EQ(one.mean, 5.0);
  EXPECT_TRUE(std::isnan(one.sd));
  EXPECT_EQ(sampleStats({}).n, 0);
}

// One record line as the harness writes it (only the fields the report reads).
std::string record(const std::string& scene, const std::string& approach, int run, bool ok, double t,
                   const std::string& guided = "") {
  return fmt::format(
      R"({{"harness_version":1,"scene":"{}","approach":"{}","run":{},"seed":{},"success":{},"planning_time_s":{},)"
      R"("time_limit_s":60,"push_time_limit_s":10,"failure_reason":{},"host":"testhost","utime":1700000000000000{}}})",
      scene, approach, run, run + 1, ok ? "true" : "false", t, ok ? "null" : "\"timeout\"",
      guided.empty() ? "" : "," + guided);
}

std::string actions(int proposed, int successful, double guidance_s) {
  return fmt::format(R"("proposed_actions":{},"successful_actions":{},"guidance_time_s":{})", proposed, successful,
                     guidance_s);
}

// 3 runs x 2 approaches x 2 scenes, time limit 60 s. Failures count at 60
// in "all runs" whatever time they recorded.
std::string handExample() {
  std::string t;
  for (const std::string& l : {
           record("scene_01", "rrt", 0, true, 10), record("scene_01", "rrt", 1, true, 20),
           record("scene_01", "rrt", 2, false, 60.4), record("scene_02", "rrt", 0, false, 60.2),
           record("scene_02", "rrt", 1, false, 60.1), record("scene_02", "rrt", 2, true, 30),
           record("scene_01", "grtc-heuristic", 0, true, 40, actions(4, 2, 10)),
           record("scene_01", "grtc-heuristic", 1, true, 50, actions(6, 3, 20)),
           record("scene_01", "grtc-heuristic", 2, false, 60, actions(8, 1, 30)),
           record("scene_02", "grtc-heuristic", 0, true, 20, actions(2, 2, 5)),
           record("scene_02", "grtc-heuristic", 1, true, 30, actions(2, 2, 5)),
           record("scene_02", "grtc-heuristic", 2, true, 40, actions(6, 2, 8)),
           std::string("this line is not JSON"),
           std::string(R"({"scene":"scene_01","approach":"rrt"})"),  // JSON, but not a record
           record("scene_01", "rrt", 0, true, 99),                   // a duplicate: the first one counts
       })
    t += l + "\n";
  return t + record("scene_02", "rrt", 0, true, 1).substr(0, 40);  // an interrupted append
}

TEST(Report, MatchesHandComputedExample) {
  TempDir dir;
  writeText(dir.path() / "results.jsonl", handExample());
  const ReportFiles files = writeReport(dir.path().string(), "");
  const Report& rep = files.report;

  EXPECT_EQ(rep.records, 12);
  EXPECT_EQ(rep.malformed_lines, 3);  // not JSON, not a record, the truncated tail
  EXPECT_EQ(rep.duplicates, 1);
  ASSERT_EQ(rep.approaches, (std::vector<std::string>{"rrt", "grtc-heuristic"}));  // baselines first
  ASSERT_EQ(rep.scenes, (std::vector<std::string>{"scene_01", "scene_02"}));
  const double t2 = 4.302653;  // t_{0.975} for 2 degrees of freedom (4.303)

  // rrt on scene_01: times 10, 20 and a failure at 60.
  const GroupStats& rrt1 = rep.per_scene[0][0];
  EXPECT_EQ(rrt1.runs, 3);
  EXPECT_NEAR(rrt1.successPercent(), 200.0 / 3, 1e-12);
  EXPECT_DOUBLE_EQ(rrt1.time_all.mean, 30.0);
  EXPECT_NEAR(rrt1.time_all.sd, std::sqrt(700.0), 1e-12);  // (400 + 100 + 900) / 2
  EXPECT_NEAR(rrt1.time_all.ci95, t2 * std::sqrt(700.0) / std::sqrt(3.0), 1e-5);
  EXPECT_DOUBLE_EQ(rrt1.time_successful.mean, 15.0);
  EXPECT_EQ(rrt1.time_successful.n, 2);

  // rrt on scene_02: 60, 60, 30 -> mean 50, sd sqrt(300), CI t2 * 10.
  const GroupStats& rrt2 = rep.per_scene[1][0];
  EXPECT_NEAR(rrt2.successPercent(), 100.0 / 3, 1e-12);
  EXPECT_DOUBLE_EQ(rrt2.time_all.mean, 50.0);
  EXPECT_NEAR(rrt2.time_all.sd, std::sqrt(300.0), 1e-12);
  EXPECT_NEAR(rrt2.time_all.ci95, t2 * 10.0, 1e-5);

  // grtc-heuristic on scene_02: 20, 30, 40.
  const GroupStats& h2 = rep.per_scene[1][1];
  EXPECT_DOUBLE_EQ(h2.successPercent(), 100.0);
  EXPECT_DOUBLE_EQ(h2.time_all.mean, 30.0);
  EXPECT_DOUBLE_EQ(h2.time_all.sd, 10.0);
  EXPECT_NEAR(h2.time_all.ci95, t2 * 10.0 / std::sqrt(3.0), 1e-5);

  // Over all scenes. rrt: 10 20 60 60 60 30 -> mean 40, sd sqrt(2600 / 5).
  const GroupStats& rrt = rep.overall[0];
  EXPECT_EQ(rrt.runs, 6);
  EXPECT_DOUBLE_EQ(rrt.successPercent(), 50.0);
  EXPECT_DOUBLE_EQ(rrt.time_all.mean, 40.0);
  EXPECT_NEAR(rrt.time_all.sd, std::sqrt(520.0), 1e-12);
  EXPECT_NEAR(rrt.time_all.ci95, 2.570582 * std::sqrt(520.0) / std::sqrt(6.0), 1e-5);  // t for 5 dof
  EXPECT_DOUBLE_EQ(rrt.time_successful.mean, 20.0);
  EXPECT_EQ(rrt.proposed_actions.n, 0);  // RTC proposes no actions
  // grtc-heuristic, Table I: proposed 4 6 8 2 2 6, successful 2 3 1 2 2 2, guidance 10 20 30 5 5 8.
  const GroupStats& h = rep.overall[1];
  EXPECT_NEAR(h.successPercent(), 500.0 / 6, 1e-12);
  EXPECT_NEAR(h.proposed_actions.mean, 28.0 / 6, 1e-12);
  EXPECT_NEAR(h.proposed_actions.sd, std::sqrt((160.0 - 28.0 * 28.0 / 6) / 5), 1e-12);
  EXPECT_DOUBLE_EQ(h.successful_actions.mean, 2.0);
  EXPECT_NEAR(h.successful_actions.sd, std::sqrt(0.4), 1e-12);
  EXPECT_DOUBLE_EQ(h.guidance_time.mean, 13.0);
  EXPECT_DOUBLE_EQ(h.guidance_time.sd, 10.0);  // (9 + 49 + 289 + 64 + 64 + 25) / 5 = 100

  // The Markdown carries the same numbers, rounded.
  EXPECT_NE(files.markdown.find("| rrt | 6 | 50 % (3) | 40.0 ± 23.9 | 20.0 ± 24.8 | - | - | - |"), std::string::npos)
      << files.markdown;
  EXPECT_NE(files.markdown.find("| scene_02 | 1/3 · 50.0 ± 43.0 | 3/3 · 30.0 ± 24.8 |"), std::string::npos)
      << files.markdown;
  EXPECT_NE(files.markdown.find("4.7 (sd 2.4) | 2.0 (sd 0.6) | 13.0 (sd 10.0) |"), std::string::npos)
      << files.markdown;
  EXPECT_EQ(readText(dir.path() / "report.md"), files.markdown);
  EXPECT_EQ(readText(dir.path() / "figure.png").substr(1, 3), "PNG");
  EXPECT_NE(readText(dir.path() / "figure.svg").find("<svg"), std::string::npos);
}

TEST(Report, OutPrefixAndEmptyFile) {
  TempDir dir;
  writeText(dir.path() / "results.jsonl", record("scene_01", "kpiece", 0, true, 3) + "\n");
  const ReportFiles files = writeReport(dir.path().string(), (dir.path() / "out" / "quick_").string());
  EXPECT_TRUE(fs::exists(dir.path() / "out" / "quick_report.md"));
  EXPECT_TRUE(fs::exists(dir.path() / "out" / "quick_figure.png"));
  EXPECT_NE(files.markdown.find("](quick_figure.png)"), std::string::npos);
  writeText(dir.path() / "results.jsonl", "garbage\n");
  EXPECT_THROW(writeReport(dir.path().string(), ""), InputError);
  EXPECT_THROW(writeReport((dir.path() / "missing").string(), ""), InputError);
}

// Records of two scene sets with the same scene names, written as the harness
// writes them now (scene_set) and as it wrote them before (scene_file only).
std::string twoSetExample() {
  auto in = [](const std::string& line, const std::string& set, bool old_style) {
    const std::string field = old_style ? fmt::format(R"("scene_file":"/src/scenes/{}/scene_01.xml",)", set)
                                        : fmt::format(R"("scene_set":"{}",)", set);
    return line.substr(0, 1) + field + line.substr(1);
  };
  std::string t;
  for (const std::string& l : {
           in(record("scene_01", "rrt", 0, true, 10), "bench", true),
           in(record("scene_01", "rrt", 1, true, 20), "bench", false),
           in(record("scene_02", "rrt", 0, false, 60), "bench", false),
           in(record("scene_01", "rrt", 0, false, 60), "bench_real", false),
           in(record("scene_01", "rrt", 1, true, 30), "bench_real", false),
           in(record("scene_01", "grtc-heuristic", 0, true, 40, actions(4, 2, 10)), "bench", false),
           in(record("scene_01", "grtc-heuristic", 0, true, 20, actions(2, 1, 5)), "bench_real", false),
           in(record("scene_01", "rrt", 1, true, 99), "bench", true),  // the same run as the second line
       })
    t += l + "\n";
  return t;
}

TEST(Report, GroupsBySceneSet) {
  TempDir dir;
  writeText(dir.path() / "results.jsonl", twoSetExample());
  const ReportFiles files = writeReport(dir.path().string(), "");
  const Report& rep = files.report;
  EXPECT_EQ(rep.records, 7);
  EXPECT_EQ(rep.duplicates, 1);  // old-style and new-style records of one run are one run
  ASSERT_EQ(rep.scenes, (std::vector<std::string>{"bench/scene_01", "bench/scene_02", "bench_real/scene_01"}));
  ASSERT_EQ(rep.scene_sets, (std::vector<std::string>{"bench", "bench_real"}));
  EXPECT_EQ(rep.scene_set_of, (std::vector<int>{0, 0, 1}));
  ASSERT_EQ(rep.approaches, (std::vector<std::string>{"rrt", "grtc-heuristic"}));
  // rrt on bench: 10, 20, a failure at 60; on bench_real: a failure at 60, 30.
  const GroupStats& rrt_bench = rep.per_set[0][0];
  EXPECT_EQ(rrt_bench.runs, 3);
  EXPECT_EQ(rrt_bench.successes, 2);
  EXPECT_DOUBLE_EQ(rrt_bench.time_all.mean, 30.0);
  EXPECT_DOUBLE_EQ(rrt_bench.time_successful.mean, 15.0);
  const GroupStats& rrt_real = rep.per_set[1][0];
  EXPECT_EQ(rrt_real.runs, 2);
  EXPECT_EQ(rrt_real.successes, 1);
  EXPECT_DOUBLE_EQ(rrt_real.time_all.mean, 45.0);
  EXPECT_EQ(rep.per_set[1][1].runs, 1);
  EXPECT_EQ(rep.overall[0].runs, 5);
  EXPECT_NE(files.markdown.find("on 3 scenes in 2 scene sets (bench, bench_real)"), std::string::npos)
      << files.markdown;
  EXPECT_NE(files.markdown.find("## Per scene set"), std::string::npos) << files.markdown;
  EXPECT_NE(files.markdown.find("| approach | bench: success | bench: time, all runs (s) | bench: time, successful "
                                "(s) | bench_real: success |"),
            std::string::npos)
      << files.markdown;
  EXPECT_NE(files.markdown.find("| rrt | 67 % (2/3) | 30.0 ± 65.7 | 15.0 ± 63.5 | 50 % (1/2) | 45.0 ± 190.6 | 30.0 "
                                "(n = 1) |"),
            std::string::npos)
      << files.markdown;
  EXPECT_NE(files.markdown.find("| bench_real/scene_01 |"), std::string::npos) << files.markdown;
}

TEST(Report, OneSetHasNoPerSetTable) {
  TempDir dir;
  writeText(dir.path() / "results.jsonl", handExample());  // records without a set (hand-written)
  const ReportFiles files = writeReport(dir.path().string(), "");
  EXPECT_EQ(files.report.scene_sets, (std::vector<std::string>{""}));
  EXPECT_EQ(files.markdown.find("## Per scene set"), std::string::npos);
}

TEST(Figure, ShortSceneLabels) {
  EXPECT_EQ(shortSceneLabel("scene_04"), "S4");
  EXPECT_EQ(shortSceneLabel("bench_real/scene_10"), "S10");
  EXPECT_EQ(shortSceneLabel("scaling/n05_s101"), "n05_s101");
}

// -------------------------------------------------------------- results file

TEST(ResultsFile, SceneIdsAndKeysCarryTheSet) {
  EXPECT_EQ(sceneSetOfFile("/src/scenes/bench_real/scene_01.xml"), "bench_real");
  EXPECT_EQ(sceneIdOfFile("/src/scenes/bench_real/scene_01.xml"), "bench_real/scene_01");
  const auto now = nlohmann::json::parse(R"({"scene":"scene_01","scene_set":"bench"})");
  const auto before = nlohmann::json::parse(R"({"scene":"scene_01","scene_file":"/a/scenes/bench/scene_01.xml"})");
  const auto hand = nlohmann::json::parse(R"({"scene":"scene_01"})");
  EXPECT_EQ(sceneIdOf(now), "bench/scene_01");
  EXPECT_EQ(sceneIdOf(before), "bench/scene_01");  // records from before scene sets resume as theirs
  EXPECT_EQ(sceneIdOf(hand), "scene_01");
  EXPECT_EQ(sceneSetOf(hand), "");
  EXPECT_EQ(runKey(nlohmann::json::parse(record("scene_01", "rrt", 0, true, 1))),
            runKey("scene_01", "rrt", 0, 60, 10));
}

TEST(ResultsFile, ParsesCompleteLinesOnly) {
  const std::string a = record("s", "rrt", 0, true, 1), b = record("s", "rrt", 1, true, 2);
  ResultsFileContents c = parseResults(a + "\n\n" + b + "\n" + b.substr(0, 10));
  EXPECT_EQ(c.records.size(), 2u);
  EXPECT_TRUE(c.truncated_tail);
  EXPECT_EQ(c.good_size_bytes, static_cast<long long>(a.size() + 2 + b.size() + 1));
  c = parseResults(a + "\n" + b);  // a complete record that lost only its newline
  EXPECT_EQ(c.records.size(), 2u);
  EXPECT_FALSE(c.truncated_tail);
  EXPECT_TRUE(c.unterminated_record);
}

TEST(ResultsFile, AppenderRepairsTheTailAndLocks) {
  TempDir dir;
  const fs::path file = dir.path() / "results.jsonl";
  const std::string a = record("s", "rrt", 0, true, 1);
  writeText(file, a + "\n" + a.substr(0, 25));
  {
    ResultsAppender appender(file.string());
    EXPECT_EQ(appender.keys().size(), 1u);
    EXPECT_THROW(ResultsAppender second(file.string()), InputError);  // one writer at a time
    appender.append(nlohmann::json::parse(record("s", "rrt", 1, false, 60)));
    EXPECT_THROW(appender.appendLine("{\"not\": \"a record\"}"), std::invalid_argument);
  }
  const std::vector<std::string> l = lines(readText(file));
  ASSERT_EQ(l.size(), 2u);
  EXPECT_EQ(l[0], a);
  EXPECT_EQ(nlohmann::json::parse(l[1])["run"], 1);
}

// ------------------------------------------------------------------ registry

TEST(Approaches, LookupByNameAndPrefix) {
  EXPECT_EQ(findApproach("rrt").name, "rrt");
  EXPECT_EQ(findApproach("kpiece").name, "kpiece");
  try {
    findApproach("nope");
    FAIL() << "no InputError";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("'nope'"), std::string::npos) << e.what();
  }
  registerApproach({"test-scripted", "for this test", [](const RunSpec&) { return RunOutcome{}; }, "DIR", {}});
  EXPECT_EQ(findApproach("test-scripted:some/dir").name, "test-scripted");
  EXPECT_EQ(approachArgument("test-scripted:some/dir"), "some/dir");
  EXPECT_THROW(findApproach("test-scripted"), InputError);   // needs its argument
  EXPECT_THROW(findApproach("test-scripted:"), InputError);  // an empty one
  EXPECT_THROW(findApproach("rrt:x"), InputError);           // takes none
  EXPECT_EQ(parseApproachList("rrt,kpiece"), (std::vector<std::string>{"rrt", "kpiece"}));
  EXPECT_THROW(parseApproachList("rrt,,kpiece"), InputError);
  EXPECT_THROW(parseApproachList("rrt,rrt"), InputError);
  EXPECT_LT(approachRank("rrt"), approachRank("kpiece"));
  EXPECT_LT(approachRank("kpiece"), approachRank("not-registered"));
}

TEST(Record, CommonFieldsAndExtras) {
  RunSpec spec{"/x/scene_04.xml", "rrt", 2, 3, 20, 10, "/tmp"};
  RunOutcome out;
  out.planning_time_s = 20.1;
  out.failure_reason = "timeout";
  out.propagations = 12;
  out.extra = {{"tree_vertices", 7}};
  const nlohmann::ordered_json r = makeRecord(spec, out, 20.5);
  EXPECT_TRUE(isRecord(nlohmann::json::parse(r.dump())));
  EXPECT_EQ(r["scene"], "scene_04");
  EXPECT_EQ(r["scene_set"], "x");
  EXPECT_EQ(sceneIdOf(nlohmann::json::parse(r.dump())), "x/scene_04");
  EXPECT_EQ(r["run"], 2);
  EXPECT_EQ(r["seed"], 3);
  EXPECT_EQ(r["failure_reason"], "timeout");
  EXPECT_TRUE(r["guidance_time_s"].is_null());
  EXPECT_EQ(r["propagations"], 12);
  EXPECT_EQ(r["tree_vertices"], 7);
  EXPECT_EQ(r["harness_version"], 1);
  out.extra = {{"scene", "clash"}};
  EXPECT_THROW(makeRecord(spec, out, 1), std::logic_error);
}

// ------------------------------------------------------------------- harness

HarnessOptions tinyExperiment(const TempDir& dir) {
  const fs::path scenes = dir.path() / "scenes";
  fs::create_directories(scenes);
  fs::copy_file(fs::path(GRTC_SOURCE_DIR) / "scenes" / "easy.xml", scenes / "easy.xml");
  HarnessOptions o;
  o.scene_dirs = {scenes.string()};
  o.approaches = {"rrt", "kpiece"};
  o.runs = 2;
  o.time_limit_s = 20;
  o.out_dir = (dir.path() / "results").string();
  o.worker_exe = GRTC_BENCH_EXE;
  o.progress = nullptr;
  return o;
}

TEST(Harness, RejectsBadOptions) {
  TempDir dir;
  const HarnessOptions good = tinyExperiment(dir);
  EXPECT_NO_THROW(validate(good));
  auto rejects = [&](auto change) {
    HarnessOptions o = good;
    change(o);
    EXPECT_THROW(validate(o), InputError);
  };
  rejects([](HarnessOptions& o) { o.runs = 0; });
  rejects([](HarnessOptions& o) { o.time_limit_s = 0; });
  rejects([](HarnessOptions& o) { o.push_time_limit_s = -1; });
  rejects([](HarnessOptions& o) { o.jobs = 0; });
  rejects([](HarnessOptions& o) { o.scene_dirs = {"/nonexistent"}; });
  rejects([&](HarnessOptions& o) { o.scene_dirs = {dir.path().string()}; });  // no .xml in it
  rejects([](HarnessOptions& o) { o.scene_dirs.clear(); });
  rejects([](HarnessOptions& o) { o.scene_dirs.push_back("/nonexistent"); });  // every set must exist
  rejects([](HarnessOptions& o) { o.approaches = {"rrt", "nope"}; });
  EXPECT_EQ(findProfile("paper").time_limit_s, 300);
  EXPECT_THROW(findProfile("slow"), InputError);
}

TEST(Harness, SceneDirListsAndSets) {
  EXPECT_EQ(parseSceneDirList("a"), (std::vector<std::string>{"a"}));
  EXPECT_EQ(parseSceneDirList("scenes/bench,scenes/bench_real"),
            (std::vector<std::string>{"scenes/bench", "scenes/bench_real"}));
  for (const char* bad : {"", "a,", ",a", "a,,b", "a,a"}) {
    try {
      parseSceneDirList(bad);
      ADD_FAILURE() << "no InputError for '" << bad << "'";
    } catch (const InputError& e) {
      EXPECT_EQ(std::string(e.what()).rfind("--scenes: ", 0), 0u) << e.what();
    }
  }
  // The profiles run both bundled sets, which exist and load.
  EXPECT_EQ(findProfile("quick").scene_sets, kDefaultSceneSets);
  EXPECT_EQ(findProfile("paper").scene_sets, kDefaultSceneSets);
  std::vector<std::string> dirs;
  for (const std::string& r : kDefaultSceneSets) dirs.push_back(std::string(GRTC_SOURCE_DIR) + "/" + r);
  const std::vector<SceneSet> sets = listSceneSets(dirs);
  ASSERT_EQ(sets.size(), 2u);
  EXPECT_EQ(sets[0].name, "bench");
  EXPECT_EQ(sets[1].name, "bench_real");
  EXPECT_EQ(sets[0].files.size(), 10u);
  EXPECT_EQ(sets[1].files.size(), 10u);
  HarnessOptions o;
  o.scene_dirs = dirs;
  o.approaches = {"rrt"};
  o.out_dir = "/tmp/unused";
  EXPECT_NO_THROW(validate(o));  // every scene of both sets loads
}

TEST(Harness, SceneSetsMustHaveDistinctNames) {
  TempDir dir;
  for (const char* sub : {"a/bench", "b/bench", "c"}) {
    fs::create_directories(dir.path() / sub);
    fs::copy_file(fs::path(GRTC_SOURCE_DIR) / "scenes" / "easy.xml", dir.path() / sub / "easy.xml");
  }
  try {
    listSceneSets({(dir.path() / "a/bench").string(), (dir.path() / "b/bench").string()});
    ADD_FAILURE() << "no InputError";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("both scene set 'bench'"), std::string::npos) << e.what();
  }
  // A scene name in two sets is fine for the planners, not for an approach
  // that finds its files by scene name.
  HarnessOptions o;
  o.scene_dirs = {(dir.path() / "a/bench").string(), (dir.path() / "c").string()};
  o.out_dir = (dir.path() / "results").string();
  o.approaches = {"rrt"};
  EXPECT_NO_THROW(validate(o));
  o.approaches = {"grtc-scripted:" + dir.path().string()};
  try {
    validate(o);
    ADD_FAILURE() << "no InputError";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("run the sets separately"), std::string::npos) << e.what();
  }
}

std::set<std::string> keysOf(const std::string& text) {
  std::set<std::string> keys;
  for (const std::string& l : lines(text)) keys.insert(runKey(nlohmann::json::parse(l)));
  return keys;
}

TEST(Harness, ResumesWithoutRerunningOrDuplicating) {
  TempDir dir;
  HarnessOptions o = tinyExperiment(dir);
  const fs::path results = fs::path(o.out_dir) / "results.jsonl";

  o.jobs = 2;
  HarnessSummary s = runHarness(o);
  EXPECT_EQ(s.total, 4);
  EXPECT_EQ(s.recorded, 4);
  EXPECT_EQ(s.unrecorded, 0);
  EXPECT_EQ(s.successes, 4);  // easy.xml: both planners solve it well within 20 s
  const std::string first = readText(results);
  ASSERT_EQ(lines(first).size(), 4u);
  ASSERT_EQ(keysOf(first).size(), 4u);
  for (const std::string& l : lines(first)) {
    const auto r = nlohmann::json::parse(l);
    EXPECT_EQ(r["seed"], 1 + r["run"].get<int>());
  }

  // The same command again: nothing to do, the file untouched.
  o.jobs = 1;
  s = runHarness(o);
  EXPECT_EQ(s.already_recorded, 4);
  EXPECT_EQ(s.recorded, 0);
  EXPECT_EQ(readText(results), first);

  // Lose one record and leave a half-written line, as a crash mid-append would.
  std::vector<std::string> kept = lines(first);
  const std::string lost_key = runKey(nlohmann::json::parse(kept[1]));
  kept.erase(kept.begin() + 1);
  std::string damaged;
  for (const std::string& l : kept) damaged += l + "\n";
  damaged += kept[0].substr(0, kept[0].size() / 2);
  writeText(results, damaged);

  o.jobs = 2;
  s = runHarness(o);
  EXPECT_EQ(s.already_recorded, 3);
  EXPECT_EQ(s.recorded, 1);
  const std::string repaired = readText(results);
  const std::vector<std::string> now = lines(repaired);
  ASSERT_EQ(now.size(), 4u);
  EXPECT_EQ(repaired.back(), '\n');
  EXPECT_EQ(keysOf(repaired), keysOf(first));
  EXPECT_EQ(runKey(nlohmann::json::parse(now.back())), lost_key);  // exactly the lost run was redone
  const ResultsFileContents c = readResultsFile(results.string());
  EXPECT_EQ(c.malformed_lines, 0);
  EXPECT_FALSE(c.truncated_tail);

  const auto run_json = nlohmann::json::parse(readText(fs::path(o.out_dir) / "run.json"));
  EXPECT_EQ(run_json["invocations"].size(), 3u);
}

TEST(Harness, RunsSeveralSceneSetsWithDistinctIds) {
  TempDir dir;
  HarnessOptions o = tinyExperiment(dir);
  const fs::path real = dir.path() / "scenes_real";
  fs::create_directories(real);
  fs::copy_file(fs::path(GRTC_SOURCE_DIR) / "scenes" / "easy.xml", real / "easy.xml");  // the same stem
  o.scene_dirs.push_back(real.string());
  o.approaches = {"rrt"};
  o.runs = 1;
  o.jobs = 2;
  const HarnessSummary s = runHarness(o);
  EXPECT_EQ(s.total, 2);
  EXPECT_EQ(s.recorded, 2);
  const std::string text = readText(fs::path(o.out_dir) / "results.jsonl");
  std::set<std::string> ids;
  for (const std::string& l : lines(text)) ids.insert(sceneIdOf(nlohmann::json::parse(l)));
  EXPECT_EQ(ids, (std::set<std::string>{"scenes/easy", "scenes_real/easy"}));
  EXPECT_EQ(keysOf(text).size(), 2u);
  const auto run_json = nlohmann::json::parse(readText(fs::path(o.out_dir) / "run.json"));
  EXPECT_EQ(run_json["invocations"][0]["scene_sets"].size(), 2u);
  EXPECT_EQ(runHarness(o).already_recorded, 2);  // resuming finds both
  const Report rep = buildReport(readResultsFile((fs::path(o.out_dir) / "results.jsonl").string()), "r");
  EXPECT_EQ(rep.scene_sets, (std::vector<std::string>{"scenes", "scenes_real"}));
  EXPECT_EQ(rep.per_set[1][0].runs, 1);
}

TEST(Harness, ChildThatFailsOrPrintsGarbageRecordsNothing) {
  TempDir dir;
  HarnessOptions o = tinyExperiment(dir);
  o.approaches = {"rrt"};
  o.runs = 1;
  for (const char* exe : {"/bin/false", "/bin/echo", "/nonexistent/grtc-bench"}) {
    o.worker_exe = exe;
    const HarnessSummary s = runHarness(o);
    EXPECT_EQ(s.recorded, 0) << exe;
    EXPECT_EQ(s.unrecorded, 1) << exe;
  }
  EXPECT_EQ(readText(fs::path(o.out_dir) / "results.jsonl"), "");
}

}  // namespace
}  // namespace grtc::bench
