// `grtc-bench run` (the experiment harness) and `grtc-bench run-one` (one
// run, in the child process the harness starts): options only.
#include <fmt/format.h>
#include <fmt/ranges.h>

#include <memory>

#include "approaches.h"
#include "commands.h"
#include "grtc/common/errors.h"
#include "harness_run.h"

namespace grtc::bench {
namespace {

void addRun(CLI::App& app) {
  struct Options {
    HarnessOptions harness;
    std::string approaches;
    std::string scenes;
  };
  auto opt = std::make_shared<Options>();
  // The default scene sets, as absolute directories of the source tree.
  auto sourceDirs = [](const std::vector<std::string>& relative) {
    std::vector<std::string> dirs;
    for (const std::string& r : relative) dirs.push_back(std::string(GRTC_SOURCE_DIR) + "/" + r);
    return dirs;
  };
  CLI::App* cmd = app.add_subcommand(
      "run", "the experiment harness: every scene x approach x run, resumable (docs/experiments.md)");
  cmd->footer(
      "Records one JSON line per run in OUT/results.jsonl as each run ends; repeating the command skips the runs "
      "already recorded. Defaults are the quick profile's.\n"
      "Exit codes: 0 every run recorded (planning failures are results), 2 bad input, 3 some runs could not be "
      "recorded (a child crashed, hung or printed garbage; re-run to retry them).");
  cmd->add_option("--scenes", opt->scenes,
                  fmt::format("scene sets: comma-separated directories, every *.xml in each; scene ids are "
                              "SET/STEM (default: {} of the source tree)",
                              fmt::join(kDefaultSceneSets, ",")));
  cmd->add_option("--approaches", opt->approaches,
                  fmt::format("comma-separated, from: {} (default: {})", fmt::join(approachNames(), ", "),
                              fmt::join(defaultApproaches(), ",")));
  cmd->add_option("--runs", opt->harness.runs, "runs per scene and approach")->capture_default_str();
  cmd->add_option("--time-limit", opt->harness.time_limit_s, "T_overall: seconds per run, wall clock")
      ->capture_default_str();
  cmd->add_option("--push-time-limit", opt->harness.push_time_limit_s,
                  "T_pushing: seconds per high-level action (guided approaches)")
      ->capture_default_str();
  cmd->add_option("--jobs", opt->harness.jobs, "runs at once, each in its own process (at most the cores)")
      ->capture_default_str();
  cmd->add_option("--out", opt->harness.out_dir, "results directory (created if needed)")->required();
  cmd->add_option("--seed", opt->harness.seed, "base seed: run r uses seed + r")->capture_default_str();
  cmd->add_option("--profile", opt->harness.profile,
                  "quick: 3 runs, 60 s, push 10 s; paper: 10 runs, 300 s, push 10 s; both on every default scene set "
                  "(explicit flags override)");
  cmd->callback([opt, cmd, sourceDirs] {
    HarnessOptions& h = opt->harness;
    h.scene_dirs = sourceDirs(kDefaultSceneSets);
    if (!h.profile.empty()) {
      const Profile p = findProfile(h.profile);
      if (cmd->count("--runs") == 0) h.runs = p.runs;
      if (cmd->count("--time-limit") == 0) h.time_limit_s = p.time_limit_s;
      if (cmd->count("--push-time-limit") == 0) h.push_time_limit_s = p.push_time_limit_s;
      h.scene_dirs = sourceDirs(p.scene_sets);
    }
    if (cmd->count("--scenes") > 0) h.scene_dirs = parseSceneDirList(opt->scenes);
    h.approaches = opt->approaches.empty() ? defaultApproaches() : parseApproachList(opt->approaches);
    h.command_line = processCommandLine();
    const HarnessSummary summary = runHarness(h);
    if (summary.unrecorded > 0) throw CommandExit{kExitInternal};
  });
}

void addRunOne(CLI::App& app) {
  auto spec = std::make_shared<RunSpec>();
  CLI::App* cmd = app.add_subcommand("run-one", "one run of the harness; prints its record as one JSON line");
  cmd->group("");  // hidden: the harness's child processes call it
  cmd->add_option("--scene", spec->scene_file, "scene file")->required();
  cmd->add_option("--approach", spec->approach, "approach name")->required();
  cmd->add_option("--run", spec->run_index, "run index")->required();
  cmd->add_option("--seed", spec->seed, "this run's seed")->required();
  cmd->add_option("--time-limit", spec->time_limit_s, "T_overall, s")->required();
  cmd->add_option("--push-time-limit", spec->push_time_limit_s, "T_pushing, s")->required();
  cmd->add_option("--out", spec->results_dir, "results directory, for artifacts")->required();
  cmd->callback([spec] { runOneToStdout(*spec); });
}

}  // namespace

void addRunCommands(CLI::App& app) {
  addRun(app);
  addRunOne(app);
}

}  // namespace grtc::bench
