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

std::string describe(const ExecutionMargins& m) {
  return fmt::format("shelf {:g} m, grasp depth {:g} m, lateral {:g} m", m.shelf_clearance_m, m.grasp_depth_margin_m,
                     m.grasp_lateral_margin_m);
}

ExecutionMargins marginsOf(const Subproblem& sub) {
  return {sub.config.limits.shelf_clearance_m, sub.grasp.depth_margin_m, sub.grasp.lateral_margin_m};
}

void applyMargins(const ExecutionMargins& margins, Subproblem& sub) {
  sub.config.limits.shelf_clearance_m = margins.shelf_clearance_m;
  sub.grasp = graspToleranceOf(margins);
}

sim::GraspTolerance graspToleranceOf(const ExecutionMargins& margins) {
  sim::GraspTolerance t;
  t.depth_margin_m = margins.grasp_depth_margin_m;
  t.lateral_margin_m = margins.grasp_lateral_margin_m;
  return t;
}

void validateGraspTolerance(const sim::Scene& scene, const sim::GraspTolerance& t) {
  const sim::GripperGeometry& g = scene.gripper();
  const double r = scene.goal().footprint_radius_m;
  const double depth_room = 0.5 * ((g.tip_x_m - g.palm_x_m + t.lateral_play_m) - 2 * r);
  const double lateral_room = g.inner_half_gap_m + t.lateral_play_m - r;
  if (!(t.depth_margin_m >= 0 && t.depth_margin_m < depth_room))
    throw InputError(fmt::format("grasp depth margin {} m: must be in [0, {:.4f}) m for the gripper of scene {}",
                                 t.depth_margin_m, depth_room, scene.label()));
  if (!(t.lateral_margin_m >= 0 && t.lateral_margin_m < lateral_room))
    throw InputError(fmt::format("grasp lateral margin {} m: must be in [0, {:.4f}) m for the gripper of scene {}",
                                 t.lateral_margin_m, lateral_room, scene.label()));
}

std::optional<GoalSpec> goalFor(const std::shared_ptr<const sim::Scene>& scene, const Subproblem& sub) {
  if (static_cast<int>(sub.start.size()) != scene->snapshotSize())
    throw InputError(fmt::format("start snapshot has {} values, scene {} needs {}", sub.start.size(),
                                 scene->label(), scene->snapshotSize()));
  if (sub.kind == SubproblemKind::kReach) {
    validateGraspTolerance(*scene, sub.grasp);
    return reachGoal(sub.grasp);
  }
  const int object = scene->objectIndex(sub.action.object);
  if (object < 0 || object == scene->goalIndex())
    throw InputError(fmt::format("{} subproblem: '{}' is not a movable non-goal object of scene {}",
                                 subproblemName(sub.kind), sub.action.object, scene->label()));
  if (sub.kind == SubproblemKind::kPush) {
    requirePositive(sub.target_radius_m, "push target radius");
    return pushGoal(object, sub.action.x, sub.action.y, sub.target_radius_m);
  }
  sim::World world(scene, sub.config.limits);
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
