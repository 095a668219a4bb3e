// Reaching-through-clutter (RTC) planning with OMPL's kinodynamic planners over
// MuJoCo physics (paper, Section III).
//
// One call sets up a fresh OMPL problem (state: robot SE(2), object poses and a
// physics snapshot per node; controls: a world-frame base twist held for a
// fixed duration), seeds OMPL, solves within a wall-clock budget, accepts only
// exact solutions, and re-simulates the plan before reporting success.
// "No plan found" is a result, not an exception; bad configuration throws
// InputError before planning starts.
#pragma once

#include <functional>
#include <limits>
#include <memory>
#include <optional>
#include <string>
#include <string_view>

#include <ompl/base/Goal.h>
#include <ompl/base/SpaceInformation.h>

#include "grtc/common/problem_limits.h"
#include "grtc/planner/physics_state_space.h"
#include "grtc/planner/plan.h"
#include "grtc/sim/world.h"

namespace grtc::planner {

enum class PlannerKind { kRrt, kKpiece };
std::string_view plannerName(PlannerKind k);
/// "rrt" or "kpiece"; nullopt otherwise.
std::optional<PlannerKind> parsePlannerKind(std::string_view name);

/// Twist bounds (facts.md): +-0.05 for reaching, +-0.1 for approach and push.
struct ControlBounds {
  double linear_mps = 0.05;
  double angular_rps = 0.05;
};

struct PlanningProgress {
  double elapsed_s = 0.0;
  double budget_s = 0.0;
  long long propagations = 0;
  long long tree_motions = 0;  ///< valid propagations, each adds one motion to the tree
};

using grtc::kMaxShelfClearanceM;
/// Throws InputError unless 0 <= clearance <= kMaxShelfClearanceM.
void validateShelfClearance(double clearance_m);

struct RtcConfig {
  PlannerKind planner = PlannerKind::kKpiece;
  double time_limit_s = 60.0;
  unsigned seed = 1;
  double control_duration_s = 1.0;
  ControlBounds bounds;
  double goal_bias = 0.1;          ///< paper: reach 0.1, approach 0.6, push 0.5
  StateSpaceConfig space;
  double progress_period_s = 0.5;
  std::function<void(const PlanningProgress&)> on_progress;  ///< optional
  std::function<bool()> should_stop;                          ///< optional cancel
  /// Before sampling, drive the goal's straight paths (if any) in simulation;
  /// the first that stays valid and reaches the goal is the plan. Costs a few
  /// ms; off for the paper's baselines.
  bool try_direct = false;
  /// Sampling after the straight paths stops after this many seconds (or at
  /// time_limit_s, whichever comes first); 0: none, only the straight paths.
  /// In-process only: plan requests to workers do not carry it (they sample
  /// until time_limit_s).
  double sampling_limit_s = std::numeric_limits<double>::infinity();
  /// Only the first this many of the goal's straight paths (0: all of them).
  /// In-process only, like sampling_limit_s.
  int direct_path_limit = 0;
  /// The validity rules every state of the plan must keep (a shelf clearance
  /// for plans a robot executes); the defaults are the paper's.
  sim::ValidityLimits limits;
  /// Optional: sees every propagation (start snapshot, twist, physics steps run).
  std::function<void(const mjtNum* start, const sim::Twist&, int steps)> on_propagate;
};

/// Throws InputError naming the first bad field.
void validate(const RtcConfig& config);

struct PlanStats {
  long long propagations = 0;
  long long valid_propagations = 0;
  long long physics_steps = 0;
  unsigned tree_vertices = 0;
  double closest_goal_distance = -1.0;  ///< of the best approximate solution; -1 if none
};

struct PlanResult {
  bool success = false;  ///< exact solution found and verified by re-simulation
  bool exact = false;
  bool verified = false;
  std::string failure_reason;  ///< "timeout", "cancelled", "verify:<violation>", "verify:goal_not_reached"
  bool direct = false;         ///< found by a straight path, not by the sampling planner
  double planning_time_s = 0.0;
  Plan plan;
  Resimulation resim;  ///< the verification run (states for pictures and files)
  PlanStats stats;
};

/// The goal of one planning problem, for OMPL and for verification.
/// A straight path for the base: waypoints (base poses) driven to in turn,
/// each at a constant world-frame twist within the bounds.
using BasePath = std::vector<Pose2>;

struct GoalSpec {
  std::function<ob::GoalPtr(const ob::SpaceInformationPtr&, const ob::State* start)> make;
  WorldGoalTest reached;
  /// Optional: straight paths worth trying before sampling (see RtcConfig::try_direct).
  std::function<std::vector<BasePath>(const sim::World& start)> direct_paths;
  /// Stop a straight path as soon as the goal holds (reach, push), or drive it
  /// to its end and test there (approach: its end is the exact approaching state).
  bool direct_stops_at_goal = true;
  /// Optional: a stricter test that straight paths are first driven to (the
  /// reach's grasp margins); only if none of them gets there are they driven
  /// to `reached`. Plans are verified against `reached` either way.
  WorldGoalTest direct_preferred = nullptr;
};
/// The reach goal: the goal object in the gripper. Its straight paths: line
/// up in front of the goal (facing it, or facing +x), then drive in, until the
/// goal is inside `margins` if they allow it (a goal against the back wall
/// cannot go deeper), else until it first counts as grasped. The sampling
/// planner's goal is the plain predicate: a smaller region would only slow it.
GoalSpec reachGoal(const sim::GraspTolerance& margins = {});

/// Drives `path` from `start` at constant twists within `bounds`, one control
/// per `control_duration_s`, stopping as soon as `goal` holds if
/// `stop_at_goal`. Empty if a rule breaks or the goal does not hold at the end.
Plan drivePath(sim::World& world, const sim::Snapshot& start, const BasePath& path,
               const ControlBounds& bounds, double control_duration_s, const WorldGoalTest& goal,
               bool stop_at_goal = true);

/// Plans from `start` (a snapshot of a world of `scene`) to `goal`.
PlanResult planRtc(const std::shared_ptr<const sim::Scene>& scene, const sim::Snapshot& start,
                   const GoalSpec& goal, const RtcConfig& config);

/// Seeds OMPL's global generator; call before any OMPL object is created.
void seedOmpl(unsigned seed);

}  // namespace grtc::planner
