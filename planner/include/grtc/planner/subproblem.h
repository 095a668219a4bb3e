// One planning subproblem of a Guided-RTC session (approach, push or reach),
// as data: everything that decides its plan (start snapshot, goal parameters,
// planner, seed, budget) and nothing else, so the same subproblem can be
// solved in this process, sent to a worker process, or re-solved from a log
// and give the same plan.
#pragma once

#include <memory>
#include <optional>
#include <string>
#include <string_view>

#include "grtc/planner/actions.h"
#include "grtc/planner/rtc_planner.h"

namespace grtc::planner {

enum class SubproblemKind { kApproach, kPush, kReach };
std::string_view subproblemName(SubproblemKind k);  ///< "approach", "push", "reach"
std::optional<SubproblemKind> parseSubproblemKind(std::string_view name);

struct Subproblem {
  SubproblemKind kind = SubproblemKind::kReach;
  int action_index = 0;       ///< 0-based index of the high-level action in its session
  HighLevelAction action;     ///< approach/push: the object and target
  double target_radius_m = 0.1;  ///< push: the goal disc
  sim::Snapshot start;
  /// Reach: straight paths end with the goal this far inside the gripper
  /// where they can (reachGoal); zero: where it first counts as grasped. The
  /// shelf clearance is in config.limits.
  sim::GraspTolerance grasp;
  /// Planner, budget, seed, bounds, goal bias, try_direct; its callbacks are
  /// the caller's (progress, cancel) and are not part of the subproblem.
  RtcConfig config;
};

/// Margins for plans a robot executes; zero: the paper's rules. The shelf
/// clearance binds every subproblem (RtcConfig::limits), the grasp margins the
/// reach's straight paths (reachGoal).
struct ExecutionMargins {
  double shelf_clearance_m = 0.0;
  double grasp_depth_margin_m = 0.0;
  double grasp_lateral_margin_m = 0.0;
  bool any() const { return shelf_clearance_m != 0 || grasp_depth_margin_m != 0 || grasp_lateral_margin_m != 0; }
};
/// "shelf 0.003 m, grasp depth 0.008 m, lateral 0.003 m" (logs, timelines).
std::string describe(const ExecutionMargins& m);
ExecutionMargins marginsOf(const Subproblem& sub);
/// Puts the margins into `sub` (config.limits and grasp).
void applyMargins(const ExecutionMargins& margins, Subproblem& sub);
sim::GraspTolerance graspToleranceOf(const ExecutionMargins& margins);

/// Throws InputError unless the goal's footprint still fits the grasp window
/// `tolerance`'s margins leave in the gripper of `scene`.
void validateGraspTolerance(const sim::Scene& scene, const sim::GraspTolerance& tolerance);

/// The goal of `sub`, built from its start state; throws InputError for an
/// unknown object, a start snapshot of the wrong size or grasp margins that
/// leave no room in the gripper, and returns nullopt
/// for an approach with no approaching state clear of the shelf.
std::optional<GoalSpec> goalFor(const std::shared_ptr<const sim::Scene>& scene, const Subproblem& sub);

/// Plans `sub` in this process. "No approach state" is a failed result with
/// failure_reason "no_approach_state".
PlanResult solveSubproblem(const std::shared_ptr<const sim::Scene>& scene, const Subproblem& sub);

/// Where a session's subproblems are solved: here (LocalSolver) or by worker
/// processes (the coordinator's solver). Blocking; honours sub.config's
/// on_progress and should_stop.
class SubproblemSolver {
 public:
  virtual ~SubproblemSolver() = default;
  virtual PlanResult solve(const Subproblem& sub) = 0;
};

class LocalSolver : public SubproblemSolver {
 public:
  explicit LocalSolver(std::shared_ptr<const sim::Scene> scene) : scene_(std::move(scene)) {}
  PlanResult solve(const Subproblem& sub) override { return solveSubproblem(scene_, sub); }

 private:
  std::shared_ptr<const sim::Scene> scene_;
};

/// What executing a verified plan did to the world.
struct ExecutionOutcome {
  bool ok = false;
  std::string reason;   ///< why not ok: "refused:stale_start", "robot_touches_shelf", ...
  sim::Snapshot state;  ///< the state after execution (also when it failed part-way); empty if unknown
};

/// Where a session's plans are carried out: nowhere but in the planner's own
/// model (PredictedExecution: the world becomes the re-simulated state), or
/// by the state server / robot (the coordinator's executor).
class PlanExecutor {
 public:
  virtual ~PlanExecutor() = default;
  /// `predicted` is the verified re-simulated end state of `plan` from `start`.
  /// An executor may return before the plan has run (ok, state = predicted)
  /// and report a failure at the next call or at settle().
  virtual ExecutionOutcome execute(const sim::Snapshot& start, const Plan& plan,
                                   const sim::Snapshot& predicted, const std::string& label) = 0;
  /// Waits until everything sent has been executed: ok if all went as
  /// predicted; state = the state the world is in (empty: unchanged).
  virtual ExecutionOutcome settle() { return {true, "", {}}; }
};

class PredictedExecution : public PlanExecutor {
 public:
  ExecutionOutcome execute(const sim::Snapshot&, const Plan&, const sim::Snapshot& predicted,
                           const std::string&) override {
    return {true, "", predicted};
  }
};

}  // namespace grtc::planner
