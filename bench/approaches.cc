#include "approaches.h"

#include <fmt/format.h>
#include <fmt/ranges.h>

#include <algorithm>
#include <mutex>

#include "grtc/common/errors.h"
#include "grtc/planner/rtc_planner.h"
#include "grtc/sim/world.h"

namespace grtc::bench {
namespace {

std::vector<ApproachInfo>& registry() {
  static std::vector<ApproachInfo> approaches;
  return approaches;
}

// RRT or KPIECE straight at the reach goal: the paper's baselines, with the
// planner defaults grtc-plan uses (reach twist bounds, goal bias 0.1).
RunOutcome runRtc(planner::PlannerKind kind, const RunSpec& spec) {
  auto scene = sim::Scene::loadFile(spec.scene_file);
  sim::World world(scene);
  planner::RtcConfig config;
  config.planner = kind;
  config.time_limit_s = spec.time_limit_s;
  config.seed = spec.seed;
  const planner::PlanResult r = planner::planRtc(scene, world.snapshot(), planner::reachGoal(), config);

  RunOutcome out;
  out.success = r.success;
  out.planning_time_s = r.planning_time_s;
  out.failure_reason = r.failure_reason;
  out.reach_time_s = r.planning_time_s;
  out.propagations = r.stats.propagations;
  out.extra = {{"num_controls", r.plan.controls.size()},
               {"path_duration_s", r.plan.totalDuration()},
               {"tree_vertices", r.stats.tree_vertices},
               {"closest_goal_distance_m", r.stats.closest_goal_distance}};
  return out;
}

}  // namespace

void registerApproach(ApproachInfo info) {
  auto& all = registry();
  auto same = std::find_if(all.begin(), all.end(), [&](const ApproachInfo& a) { return a.name == info.name; });
  if (same != all.end()) *same = std::move(info);
  else all.push_back(std::move(info));
}

void registerApproach(std::string name, std::string description, ApproachRunner run) {
  registerApproach({std::move(name), std::move(description), std::move(run), /*argument=*/"", /*check=*/{}});
}

void registerBuiltinApproaches() {
  static std::once_flag once;
  std::call_once(once, [] {
    registerApproach("rrt", "OMPL kinodynamic RRT straight to the reach goal (paper baseline)",
                     [](const RunSpec& s) { return runRtc(planner::PlannerKind::kRrt, s); });
    registerApproach("kpiece", "OMPL KPIECE1 straight to the reach goal (paper baseline)",
                     [](const RunSpec& s) { return runRtc(planner::PlannerKind::kKpiece, s); });
    registerGuidedApproaches();  // guided_approaches.cc
  });
}

std::string approachArgument(std::string_view approach) {
  const size_t colon = approach.find(':');
  return colon == std::string_view::npos ? std::string() : std::string(approach.substr(colon + 1));
}

const ApproachInfo& findApproach(const std::string& name) {
  registerBuiltinApproaches();
  const auto& all = registry();
  const size_t colon = name.find(':');
  const std::string prefix = name.substr(0, colon);
  for (const ApproachInfo& a : all) {
    if (colon == std::string::npos && !a.takesArgument() && a.name == name) return a;
    if (colon != std::string::npos && a.takesArgument() && a.name == prefix) {
      if (colon + 1 == name.size()) throw InputError(fmt::format("approach '{}': missing argument after ':'", name));
      return a;
    }
  }
  throw InputError(fmt::format("unknown approach '{}' (known: {})", name, fmt::join(approachNames(), ", ")));
}

std::vector<std::string> approachNames() {
  registerBuiltinApproaches();
  std::vector<std::string> names;
  for (const ApproachInfo& a : registry()) names.push_back(a.takesArgument() ? a.name + ":" + a.argument : a.name);
  std::sort(names.begin(), names.end());
  return names;
}

std::vector<std::string> defaultApproaches() {
  registerBuiltinApproaches();
  std::vector<std::string> names;
  for (const ApproachInfo& a : registry())
    if (!a.takesArgument() && !a.ablation) names.push_back(a.name);
  return names;  // registration order: baselines first, as in the paper's figure
}

int approachRank(const std::string& name) {
  registerBuiltinApproaches();
  const auto& all = registry();
  const std::string prefix = name.substr(0, name.find(':'));
  for (size_t i = 0; i < all.size(); ++i)
    if (all[i].name == (all[i].takesArgument() ? prefix : name)) return static_cast<int>(i);
  return static_cast<int>(all.size());
}

std::vector<std::string> parseApproachList(const std::string& list) {
  std::vector<std::string> names;
  size_t begin = 0;
  while (begin <= list.size()) {
    size_t end = list.find(',', begin);
    if (end == std::string::npos) end = list.size();
    const std::string name = list.substr(begin, end - begin);
    if (name.empty()) throw InputError(fmt::format("--approaches: empty name in '{}'", list));
    findApproach(name);
    if (std::find(names.begin(), names.end(), name) != names.end())
      throw InputError(fmt::format("--approaches: '{}' is listed twice", name));
    names.push_back(name);
    begin = end + 1;
  }
  return names;
}

}  // namespace grtc::bench
