#include "grtc/planner/subproblem.h"

#include <fmt/format.h>

#include "grtc/common/errors.h"
#include "grtc/planner/grasp_goal.h"
#include "grtc/planner/push_problem.h"

namespace grtc::planner {

std::string_view subproblemName(SubproblemKind k) {
  switch (k) {
    case SubproblemKind::kApproach: return "approach";
    case SubproblemKind::kPush: return "push";
    case SubproblemKind::kReach: return "reach";
  }
  return "?";
}

std::optional<SubproblemKind> parseSubproblemKind(std::string_view name) {
  for (auto k : {SubproblemKind::kApproach, SubproblemKind::kPush, SubproblemKind::kReach})
    if (subproblemName(k) == name) return k;
  return std::nullopt;
}

std::optional<GoalSpec> goalFor(const std::shared_ptr<const sim::Scene>& scene, const Subproblem& sub) {
  if (static_cast<int>(sub.start.size()) != scene->snapshotSize())
    throw InputError(fmt::format("start snapshot has {} values, scene {} needs {}", sub.start.size(),
                                 scene->label(), scene->snapshotSize()));
  if (sub.kind == SubproblemKind::kReach) return reachGoal();
  const int object = scene->objectIndex(sub.action.object);
  if (object < 0 || object == scene->goalIndex())
    throw InputError(fmt::format("{} subproblem: '{}' is not a movable non-goal object of scene {}",
                                 subproblemName(sub.kind), sub.action.object, scene->label()));
  if (sub.kind == SubproblemKind::kPush) {
    requirePositive(sub.target_radius_m, "push target radius");
    return pushGoal(object, sub.action.x, sub.action.y, sub.target_radius_m);
  }
  sim::World world(scene);
  world.restore(sub.start);
  const auto candidates = approachStates(world, object, sub.action.x, sub.action.y);
  if (candidates.empty()) return std::nullopt;
  return approachGoal(candidates);
}

PlanResult solveSubproblem(const std::shared_ptr<const sim::Scene>& scene, const Subproblem& sub) {
  const std::optional<GoalSpec> goal = goalFor(scene, sub);
  if (!goal) {
    PlanResult none;
    none.failure_reason = "no_approach_state";
    return none;
  }
  return planRtc(scene, sub.start, *goal, sub.config);
}

}  // namespace grtc::planner
