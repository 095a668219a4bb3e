#include "grtc/planner/session_report.h"

#include <fmt/format.h>

namespace grtc::planner {

nlohmann::json actionsJson(const SessionResult& r) {
  nlohmann::json actions = nlohmann::json::array();
  for (const ActionRecord& a : r.actions)
    actions.push_back({{"action", describe(a.outcome.action)},
                       {"success", a.outcome.success},
                       {"failed_phase", a.outcome.failed_phase},
                       {"reason", a.outcome.reason},
                       {"guidance_s", a.guidance_s},
                       {"approach_s", a.approach_s},
                       {"push_s", a.push_s}});
  return actions;
}

nlohmann::json proposalsJson(const SessionResult& r) {
  nlohmann::json proposals = nlohmann::json::array();
  for (const SessionResult::Proposal& p : r.proposals)
    proposals.push_back({{"at_s", p.at_s}, {"action", p.action}, {"reason", p.reason}});
  return proposals;
}

nlohmann::json sessionJson(const SessionResult& r) {
  return {{"success", r.success},
          {"outcome", outcomeClass(r)},
          {"failed_executions", r.failed_executions},
          {"planning_time_s", r.total_time_s},
          {"guidance_time_s", r.guidance_time_s},
          {"action_planning_time_s", r.action_planning_time_s},
          {"reach_time_s", r.reach_time_s},
          {"reach_probes", r.reach_probes},
          {"reach_probe_time_s", r.reach_probe_time_s},
          {"reached_by_probe", r.reached_by_probe},
          {"background_reaches", r.background_reaches},
          {"background_reach_time_s", r.background_reach_time_s},
          {"reached_by_background", r.reached_by_background},
          {"filtered_proposals", r.filtered_proposals},
          {"proposed_actions", r.proposed_actions},
          {"successful_actions", r.successful_actions},
          {"failure_reason", r.failure_reason.empty() ? nullptr : nlohmann::json(r.failure_reason)},
          {"failures", r.failures},
          {"actions", actionsJson(r)},
          {"proposals", proposalsJson(r)},
          {"num_controls", r.executed.controls.size()}};
}

std::string sessionText(const SessionResult& r) {
  std::string out;
  for (const ActionRecord& a : r.actions)
    out += fmt::format("  {:<34} {}\n", describe(a.outcome.action),
                       a.outcome.success ? fmt::format("ok ({:.1f} s)", a.approach_s + a.push_s)
                                         : fmt::format("failed in {}: {}", a.outcome.failed_phase, a.outcome.reason));
  out += fmt::format("{}: {:.1f} s in all ({:.1f} s guidance, {:.1f} s actions, {:.1f} s reach of which {:.1f} s in "
                     "{} probes), {} of {} actions succeeded{}",
                     r.success ? "success" : "no plan (" + r.failure_reason + ")", r.total_time_s, r.guidance_time_s,
                     r.action_planning_time_s, r.reach_time_s, r.reach_probe_time_s, r.reach_probes,
                     r.successful_actions, r.proposed_actions,
                     r.reached_by_probe        ? " (reached by a probe)"
                     : r.reached_by_background ? " (reached by the reach planned beside the actions)"
                                               : "");
  if (r.background_reaches > 0)
    out += fmt::format("\n  beside the actions: {} reaches started, {:.1f} s of planning", r.background_reaches,
                       r.background_reach_time_s);
  return out;
}

void writeExecutedPlan(const std::string& path, const std::shared_ptr<const sim::Scene>& scene,
                       const sim::Snapshot& start, const SessionResult& r, const std::string& planner_label,
                       unsigned seed) {
  if (!scene || r.executed.controls.empty()) return;
  sim::World world(scene);
  const Resimulation executed = resimulate(world, start, r.executed, [](const sim::World& w) { return w.goalReached(); });
  std::vector<std::string> names;
  for (const auto& o : scene->objects()) names.push_back(o.name);
  writePlanFile(path, {scene->label(), planner_label, seed, r.total_time_s, scene->model()->opt.timestep}, r.executed,
                executed.states, names);
}

}  // namespace grtc::planner
