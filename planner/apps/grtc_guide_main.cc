// grtc-guide: one Guided-RTC session (paper, Algorithm 1) on a scene, with
// actions from a file or from the straight-line heuristic.
#include <CLI/CLI.hpp>
#include <fmt/format.h>
#include <unistd.h>

#include <cstdio>
#include <fstream>
#include <nlohmann/json.hpp>

#include "grtc/common/errors.h"
#include "grtc/common/tool_main.h"
#include "grtc/planner/action_source_factory.h"
#include "grtc/planner/background_reach.h"
#include "grtc/planner/guided_session.h"
#include "grtc/planner/scripted_source.h"
#include "grtc/planner/session_report.h"

namespace {

using namespace grtc;

struct Options {
  std::string scene;
  std::string source = "heuristic";
  std::string planner = "kpiece";
  double time_limit_s = 300.0;
  double push_time_limit_s = 10.0;
  unsigned seed = 1;
  double reach_probe_s = planner::GuidedConfig{}.reach_probe_s;
  bool short_blocked_probes = planner::GuidedConfig{}.short_blocked_probes;
  double blocked_probe_sampling_s = planner::GuidedConfig{}.blocked_probe_sampling_s;
  bool background_reach = false;
  bool json = false;
  std::string plan_out;
  std::string actions_out;
};

nlohmann::json toJson(const planner::SessionResult& r, const Options& opt) {
  nlohmann::json j = planner::sessionJson(r);
  j.update({{"scene", opt.scene},
            {"source", opt.source},
            {"planner", opt.planner},
            {"seed", opt.seed},
            {"background_reach", opt.background_reach},
            {"time_limit_s", opt.time_limit_s},
            {"push_time_limit_s", opt.push_time_limit_s}});
  return j;
}

int run(const Options& opt) {
  const auto kind = planner::parsePlannerKind(opt.planner);
  if (!kind) throw InputError(fmt::format("--planner: unknown planner '{}' (rrt, kpiece)", opt.planner));
  planner::GuidedConfig config;
  config.planner = *kind;
  config.overall_time_s = opt.time_limit_s;
  config.pushing_time_s = opt.push_time_limit_s;
  config.seed = opt.seed;
  config.reach_probe_s = opt.reach_probe_s;
  config.short_blocked_probes = opt.short_blocked_probes;
  config.blocked_probe_sampling_s = opt.blocked_probe_sampling_s;
  auto scene = sim::Scene::loadFile(opt.scene);
  auto source = planner::makeActionSource(opt.source, opt.seed);

  const bool tty = isatty(fileno(stderr));
  std::string last_phase;
  auto progress = [&](const planner::SessionProgress& p) {
    const std::string line = fmt::format("[{:5.1f} / {:.0f} s] action {}: {} {}{}", p.session_elapsed_s,
                                         p.session_budget_s, p.action_index + 1, p.phase, p.action,
                                         p.phase_budget_s > 0 ? fmt::format(" ({:.1f} / {:.1f} s)", p.phase_elapsed_s,
                                                                            p.phase_budget_s)
                                                              : "");
    if (tty) fmt::print(stderr, "\r{}\x1b[K", line);
    else if (!opt.json && p.phase != last_phase) fmt::print(stderr, "{}\n", line);
    last_phase = p.phase;
  };
  sim::World world(scene);
  const sim::Snapshot start = world.snapshot();
  // A spare core plans the reach beside the actions (not reproducible to
  // the bit: which of two threads finds a plan first depends on timing).
  planner::LocalSolver background_solver(scene);
  planner::ThreadedBackgroundReach background(background_solver);
  planner::SessionBackends backends;
  if (opt.background_reach) backends.background_reach = &background;
  const planner::SessionResult r = planner::runGuidedSession(scene, start, *source, config, progress, backends);
  if (tty) fmt::print(stderr, "\n");

  if (!opt.plan_out.empty()) planner::writeExecutedPlan(opt.plan_out, scene, start, r, "guided:" + opt.source, opt.seed);
  if (!opt.actions_out.empty()) {
    // The pushes that worked, then the reach: guidance to replay with
    // --source scripted:FILE or grtc-bench's grtc-scripted approach.
    std::vector<planner::HighLevelAction> replay;
    for (const planner::ActionRecord& a : r.actions)
      if (a.outcome.success) replay.push_back(a.outcome.action);
    if (r.reached_reach_action) replay.push_back(planner::HighLevelAction::reach());
    std::ofstream out(opt.actions_out);
    out << "# recorded by grtc-guide --source " << opt.source << " --seed " << opt.seed << " on " << opt.scene
        << (r.success ? " (reached)" : " (not reached)") << "\n"
        << planner::formatActions(replay);
    if (!out) throw InputError(fmt::format("--actions-out {}: cannot write", opt.actions_out));
  }
  if (opt.json) {
    fmt::print("{}\n", toJson(r, opt).dump());
  } else {
    fmt::print("{}{}\n", planner::sessionText(r),
               opt.plan_out.empty() || r.executed.controls.empty() ? "" : ", executed plan written to " + opt.plan_out);
  }
  return r.success ? kExitOk : kExitNoSolution;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{
      "grtc-guide: a Guided-RTC session: high-level actions (from a file or the straight-line heuristic)\n"
      "become approach, push and reach planning problems.\n"
      "Exit codes: 0 goal reached with a verified plan, 1 not reached, 2 bad input, 3 internal error."};
  Options opt;
  app.add_option("--scene", opt.scene, "scene MJCF file (docs/scenes.md)")->required();
  app.add_option("--source", opt.source, "scripted:FILE, heuristic or heuristic-paper")->capture_default_str();
  app.add_option("--planner", opt.planner, "rrt or kpiece")->capture_default_str();
  app.add_option("--time-limit", opt.time_limit_s, "T_overall, seconds")->capture_default_str();
  app.add_option("--push-time-limit", opt.push_time_limit_s, "T_pushing, seconds")->capture_default_str();
  app.add_option("--seed", opt.seed, "session seed")->capture_default_str();
  app.add_option("--reach-probe", opt.reach_probe_s,
                 "reach probes between actions: first budget, seconds (doubles on an unchanged state; 0: none)")
      ->capture_default_str();
  app.add_option("--short-blocked-probes", opt.short_blocked_probes,
                 "probes follow the proposal: none before a proposed reach, and before a proposed push on a new "
                 "state only the straight paths and --blocked-probe-sampling seconds of sampling")
      ->capture_default_str();
  app.add_option("--blocked-probe-sampling", opt.blocked_probe_sampling_s,
                 "sampling after the straight paths of a short probe, seconds")
      ->capture_default_str();
  app.add_flag("--background-reach", opt.background_reach,
               "plan the reach on a thread of its own beside the actions instead of probes between them "
               "(for a spare core; timing decides which plan wins, so runs are not bit-reproducible)");
  app.add_flag("--json", opt.json, "one JSON object with the outcome on stdout");
  app.add_option("--plan-out", opt.plan_out, "write the executed plan here (docs/plan_format.md)");
  app.add_option("--actions-out", opt.actions_out,
                 "write the successful actions and the reach as an action file (replayable guidance)");
  return runTool("grtc-guide", app, argc, argv, [&] { return run(opt); });
}
