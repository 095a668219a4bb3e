// The approaches the experiment harness compares, behind one registry.
//
// An approach turns one run (a scene, a seed, the time budgets) into a
// RunOutcome. The harness owns everything else: which runs to make, their
// seeds, child processes, the record's common fields and the results file.
// Runners are called in a fresh `grtc-bench run-one` process, so they may
// seed OMPL (process-global) freely and need no locking.
//
// Adding approaches (e.g. the guided ones, in bench/guided_approaches.cc):
//   1. In that file, define `void registerGuidedApproaches()` calling
//        registerApproach("grtc-heuristic", "Guided-RTC, straight-line heuristic", runHeuristic);
//        registerApproach({"grtc-scripted", "Guided-RTC, actions from DIR", runScripted,
//                          /*argument=*/"DIR", /*check=*/checkScriptDir});
//      An approach with an argument is looked up by the prefix before ':'
//      ("grtc-scripted:actions/"); approachArgument(spec.approach) gives "actions/".
//   2. Declare it below and call it from registerBuiltinApproaches() in
//      approaches.cc; add the file to bench/CMakeLists.txt.
#pragma once

#include <functional>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include <nlohmann/json.hpp>

namespace grtc::bench {

/// Everything one run needs. Times are wall-clock seconds.
struct RunSpec {
  std::string scene_file;
  std::string approach;       ///< the full name, e.g. "rrt" or "grtc-scripted:actions/"
  int run_index = 0;          ///< 0-based
  unsigned seed = 1;          ///< base seed + run_index
  double time_limit_s = 60;   ///< T_overall: the whole run (for RTC: the planning budget)
  double push_time_limit_s = 10;  ///< T_pushing: approach + push of one action (guided only)
  std::string results_dir;    ///< where a runner may write artifacts (plans, logs)
};

/// What an approach reports. Optional fields are written as null when unset
/// ("does not apply": RTC proposes no actions).
struct RunOutcome {
  bool success = false;
  double planning_time_s = 0;  ///< total: RTC planning time, or the guided session's total
  std::string failure_reason;  ///< empty on success
  std::optional<int> proposed_actions;
  std::optional<int> successful_actions;
  std::optional<double> guidance_time_s;
  std::optional<double> action_planning_time_s;
  std::optional<double> reach_time_s;
  std::optional<long long> propagations;
  nlohmann::json extra = nlohmann::json::object();  ///< approach-specific fields, merged into the record
};

using ApproachRunner = std::function<RunOutcome(const RunSpec&)>;
/// Optional up-front check of an approach name against the scenes of an
/// experiment (e.g. that DIR holds a script per scene); throws InputError.
using ApproachCheck =
    std::function<void(const std::string& approach, const std::vector<std::string>& scene_files)>;

struct ApproachInfo {
  std::string name;         ///< exact name, or the prefix before ':' when it takes an argument
  std::string description;  ///< one line, for --help
  ApproachRunner run;
  std::string argument;     ///< non-empty: used as "name:<argument>" (e.g. "DIR"); shown in help
  ApproachCheck check;      ///< optional
  bool ablation = false;    ///< measures one feature: run only when named, not by default
  bool takesArgument() const { return !argument.empty(); }
};

/// Adds (or replaces) an approach.
void registerApproach(ApproachInfo info);
/// The common case: no argument, no check.
void registerApproach(std::string name, std::string description, ApproachRunner run);

/// The Guided-RTC approaches (guided_approaches.cc).
void registerGuidedApproaches();

/// Registers the approaches compiled into grtc_bench ("rrt", "kpiece", and
/// whatever step 2 above adds). Idempotent; called by findApproach.
void registerBuiltinApproaches();

/// The approach `name` names: an exact match, or an entry taking an argument
/// whose name is the part before ':'. Throws InputError naming `name` and the known ones.
const ApproachInfo& findApproach(const std::string& name);

/// "DIR" for "grtc-scripted:DIR"; "" when there is no ':'.
std::string approachArgument(std::string_view approach);

/// Registered approaches, sorted ("grtc-scripted:DIR" for those taking an argument).
std::vector<std::string> approachNames();

/// The approaches run when --approaches is not given: every registered one
/// that takes no argument and is not an ablation.
std::vector<std::string> defaultApproaches();

/// Where `name` sorts in reports: registration order (the paper's baselines
/// first), names not registered last.
int approachRank(const std::string& name);

/// Splits "a,b,c" into names, each checked with findApproach.
std::vector<std::string> parseApproachList(const std::string& list);

}  // namespace grtc::bench
