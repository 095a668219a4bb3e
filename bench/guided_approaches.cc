// The Guided-RTC approaches of the experiment harness (approaches.h).
//
//   grtc-heuristic        our straight-line heuristic (improved variant) with
//                         straight-path attempts before sampling
//   grtc-heuristic-paper  the paper's heuristic and planning (no straight paths)
//   grtc-scripted:DIR     recorded guidance, as the paper benchmarked its
//                         operators: DIR/<scene>.jsonl is replayed once per
//                         scene (pushes planned and executed with a fixed
//                         seed), then each run plans the reach from the state
//                         the pushes left
#include <fmt/format.h>
#include <sys/file.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>

#include "approaches.h"
#include "grtc/common/errors.h"
#include "grtc/planner/background_reach.h"
#include "grtc/planner/guided_session.h"
#include "grtc/planner/scripted_source.h"
#include "grtc/planner/straight_line_heuristic.h"
#include "grtc/planner/tuning_options.h"

namespace grtc::bench {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;

planner::GuidedConfig guidedConfig(const RunSpec& spec) {
  planner::GuidedConfig c;
  c.overall_time_s = spec.time_limit_s;
  c.pushing_time_s = spec.push_time_limit_s;
  c.seed = spec.seed;
  return c;
}

RunOutcome outcomeOf(const planner::SessionResult& r) {
  RunOutcome out;
  out.success = r.success;
  out.planning_time_s = r.total_time_s;
  out.failure_reason = r.failure_reason;
  out.proposed_actions = r.proposed_actions;
  out.successful_actions = r.successful_actions;
  out.guidance_time_s = r.guidance_time_s;
  out.action_planning_time_s = r.action_planning_time_s;
  out.reach_time_s = r.reach_time_s;
  out.extra = {{"failures", r.failures},
               {"num_controls", r.executed.controls.size()},
               {"reach_probes", r.reach_probes},
               {"reach_probe_time_s", r.reach_probe_time_s},
               {"reached_by_probe", r.reached_by_probe},
               {"background_reaches", r.background_reaches},
               {"background_reach_time_s", r.background_reach_time_s},
               {"reached_by_background", r.reached_by_background},
               {"filtered_proposals", r.filtered_proposals}};
  return out;
}

/// How a heuristic session plans the reach besides the source's "reach".
enum class ReachBeside { kNone, kProbes, kThread };

RunOutcome runHeuristic(planner::HeuristicVariant variant, const RunSpec& spec, ReachBeside beside) {
  auto scene = sim::Scene::loadFile(spec.scene_file);
  sim::World world(scene);
  planner::HeuristicConfig hc;
  hc.variant = variant;
  planner::GuidedConfig config = guidedConfig(spec);
  config.try_direct = variant == planner::HeuristicVariant::kImproved;
  if (beside == ReachBeside::kNone) config.reach_probe_s = 0;
  const std::string with = "grtc-heuristic-with:";
  if (spec.approach.rfind(with, 0) == 0) planner::applyTuningOptions(approachArgument(spec.approach), hc, config, "grtc-heuristic-with");
  planner::StraightLineHeuristic source(hc, spec.seed);
  planner::LocalSolver solver(scene);
  planner::ThreadedBackgroundReach thread(solver);
  planner::SessionBackends backends;
  if (beside == ReachBeside::kThread) backends.background_reach = &thread;
  return outcomeOf(planner::runGuidedSession(scene, world.snapshot(), source, config, {}, backends));
}

std::string scriptFor(const std::string& dir, const std::string& scene_file) {
  return (fs::path(dir) / (fs::path(scene_file).stem().string() + ".jsonl")).string();
}

void checkScriptDir(const std::string& approach, const std::vector<std::string>& scene_files) {
  const std::string dir = approachArgument(approach);
  for (const std::string& scene : scene_files) {
    const std::string path = scriptFor(dir, scene);
    if (!fs::exists(path))
      throw InputError(fmt::format("approach {}: no action file {} for scene {}", approach, path, scene));
    planner::ScriptedSource::fromFile(path);  // malformed files fail before any run starts
  }
}

/// The pushes of a script, planned and executed once per scene; cached in the
/// results directory so every run (and every parallel job) starts the reach
/// from the same state. A lock keeps two jobs from computing it at once.
json scriptedPushPhase(const RunSpec& spec, const std::shared_ptr<const sim::Scene>& scene) {
  const fs::path cache_dir = fs::path(spec.results_dir) / "scripted";
  fs::create_directories(cache_dir);
  const fs::path cache = cache_dir / (fs::path(spec.scene_file).stem().string() + ".json");
  const int lock_fd = ::open((cache.string() + ".lock").c_str(), O_CREAT | O_RDWR, 0644);
  if (lock_fd >= 0) ::flock(lock_fd, LOCK_EX);
  json phase;
  if (std::ifstream in(cache); in) {
    in >> phase;
  } else {
    sim::World world(scene);
    planner::ScriptedSource source =
        planner::ScriptedSource::fromFile(scriptFor(approachArgument(spec.approach), spec.scene_file));
    planner::GuidedConfig config = guidedConfig(spec);
    config.seed = 1;  // once per scene, whatever the run
    config.stop_before_reach = true;
    const planner::SessionResult r = planner::runGuidedSession(scene, world.snapshot(), source, config);
    phase = outcomeOf(r).extra;
    phase["reached_reach_action"] = r.reached_reach_action;
    phase["failure_reason"] = r.failure_reason;
    phase["total_time_s"] = r.total_time_s;
    phase["guidance_time_s"] = r.guidance_time_s;
    phase["action_planning_time_s"] = r.action_planning_time_s;
    phase["proposed_actions"] = r.proposed_actions;
    phase["successful_actions"] = r.successful_actions;
    phase["state"] = r.final_state;
    std::ofstream(cache) << phase.dump() << "\n";
  }
  if (lock_fd >= 0) ::close(lock_fd);
  return phase;
}

RunOutcome runScripted(const RunSpec& spec) {
  auto scene = sim::Scene::loadFile(spec.scene_file);
  const json phase = scriptedPushPhase(spec, scene);
  RunOutcome out;
  out.proposed_actions = phase["proposed_actions"].get<int>();
  out.successful_actions = phase["successful_actions"].get<int>();
  out.guidance_time_s = phase["guidance_time_s"].get<double>();
  out.action_planning_time_s = phase["action_planning_time_s"].get<double>();
  const double pushes_s = phase["total_time_s"].get<double>();
  out.planning_time_s = pushes_s;
  out.reach_time_s = 0.0;
  if (!phase["reached_reach_action"].get<bool>()) {
    out.failure_reason = "script:" + phase["failure_reason"].get<std::string>();
    return out;
  }
  const double left = spec.time_limit_s - pushes_s;
  if (left <= 0) {
    out.failure_reason = "out_of_time";
    return out;
  }
  planner::RtcConfig config;
  config.time_limit_s = left;
  config.seed = spec.seed;
  config.try_direct = true;
  const planner::PlanResult r =
      planner::planRtc(scene, phase["state"].get<sim::Snapshot>(), planner::reachGoal(), config);
  out.success = r.success;
  out.reach_time_s = r.planning_time_s;
  out.planning_time_s = pushes_s + r.planning_time_s;
  out.failure_reason = r.success ? "" : "reach:" + r.failure_reason;
  out.propagations = r.stats.propagations;
  return out;
}

ApproachRunner heuristicRun(planner::HeuristicVariant variant, ReachBeside beside) {
  return [variant, beside](const RunSpec& s) { return runHeuristic(variant, s, beside); };
}

}  // namespace

void registerGuidedApproaches() {
  using planner::HeuristicVariant;
  registerApproach("grtc-heuristic",
                   "Guided-RTC with the improved straight-line heuristic, straight-path attempts and reach probes",
                   heuristicRun(HeuristicVariant::kImproved, ReachBeside::kProbes));
  // Ablations: run only when named.
  auto ablation = [](std::string name, std::string description, ApproachRunner run) {
    ApproachInfo info;
    info.name = std::move(name);
    info.description = std::move(description);
    info.run = std::move(run);
    info.ablation = true;
    registerApproach(std::move(info));
  };
  ablation("grtc-heuristic-noprobe", "grtc-heuristic without reach probes (what they add)",
           heuristicRun(HeuristicVariant::kImproved, ReachBeside::kNone));
  // Two threads per run: compare with grtc-heuristic at --jobs of half the cores.
  ablation("grtc-heuristic-beside",
           "grtc-heuristic with the reach planned on a thread beside the actions (2 cores per run)",
           heuristicRun(HeuristicVariant::kImproved, ReachBeside::kThread));
  {
    ApproachInfo info;
    info.name = "grtc-heuristic-with";
    info.description = "grtc-heuristic with session or heuristic options set (KEY=VALUE+KEY=VALUE), to compare defaults";
    info.run = heuristicRun(HeuristicVariant::kImproved, ReachBeside::kProbes);
    info.argument = "KEY=VALUE+...";
    info.check = [](const std::string& approach, const std::vector<std::string>&) {
      planner::HeuristicConfig hc;
      planner::GuidedConfig gc;
      planner::applyTuningOptions(approachArgument(approach), hc, gc, "grtc-heuristic-with");
    };
    info.ablation = true;
    registerApproach(std::move(info));
  }
  // The paper's algorithm as published: no probes.
  registerApproach("grtc-heuristic-paper", "Guided-RTC with the paper's straight-line heuristic and planning",
                   heuristicRun(HeuristicVariant::kPaper, ReachBeside::kNone));
  registerApproach({"grtc-scripted", "Guided-RTC replaying DIR/<scene>.jsonl once per scene, then the reach",
                    runScripted, /*argument=*/"DIR", /*check=*/checkScriptDir});
}

}  // namespace grtc::bench
