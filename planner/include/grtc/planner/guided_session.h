// Guided-RTC (paper, Algorithm 1): high-level actions turned into approach,
// push and reach planning problems, under the time budgets T_pushing and
// T_overall.
//
// A push action: plan to either approaching state (one multi-goal problem),
// re-simulate that plan to get the state actually reached, plan the push from
// it; both within T_pushing of wall-clock time. If either fails, the action
// fails and the next one is requested; on success both plans are executed
// (re-simulated, verified) and the session continues from the resulting state.
// "Reach": RTC planning with the time left of T_overall.
#pragma once

#include <chrono>
#include <functional>
#include <map>
#include <memory>
#include <optional>
#include <set>
#include <string>
#include <vector>

#include "grtc/planner/actions.h"
#include "grtc/planner/plan.h"
#include "grtc/planner/rtc_planner.h"
#include "grtc/planner/subproblem.h"

namespace grtc::planner {

class BackgroundReach;

struct GuidedConfig {
  double overall_time_s = 300.0;   ///< T_overall: guidance + action planning + reach
  double pushing_time_s = 10.0;    ///< T_pushing: approach + push of one action
  /// Caps within T_pushing on the approach and on the push planning of one
  /// action (0: none, each may use what T_pushing leaves). Why: on bench_real
  /// a push that sampling found took 0.1 to 5.5 s, a failed one used all that
  /// was left (8 s on average); a capped failure leaves time for the next action.
  /// 5 s each by measurement (BENCHMARKS.md, issue 12: bench_real quick profile,
  /// 23/30 at 20.4 s against 21/30 at 22.2 s without, same run).
  double approach_limit_s = 5.0;
  double push_limit_s = 5.0;
  double target_diameter_m = 0.2;  ///< d: the push target disc of actions without a radius of their own
  PlannerKind planner = PlannerKind::kKpiece;
  unsigned seed = 1;               ///< each planning call derives its own seed from it
  double control_duration_s = 1.0;
  ControlBounds reach_bounds{0.05, 0.05};
  ControlBounds push_bounds{0.1, 0.1};  ///< approach and push
  double reach_goal_bias = 0.1;
  double approach_goal_bias = 0.6;
  double push_goal_bias = 0.5;
  int max_actions = 200;             ///< a bound on proposals, whatever the source
  /// After a push, back the base off this far along its -x at the push speed
  /// bound (the original did 0.15 m along world -x), if that motion is valid:
  /// the next plans start clear of the object just pushed. 0 disables it.
  double retreat_m = 0.15;
  bool stop_before_reach = false;    ///< end when the source says "reach" (scripted benchmarks)
  /// Try each problem's straight paths before sampling (RtcConfig::try_direct).
  bool try_direct = true;
  /// Phases that skip straight paths even when try_direct is on (benchmarks
  /// that time the sampling planner on one kind of subproblem).
  std::set<SubproblemKind> sample_only;
  /// Closed loop (a robot executes): when the reach's execution fails (the
  /// robot stopped, or the goal is not in the gripper as observed), plan the
  /// reach again from the observed state, up to `reach_retries` times in a
  /// row, then ask the source again, while time is left, instead of ending
  /// the session. Pushes always go on from the observed state.
  bool replan_after_execution = false;
  /// The operator (or heuristic) asked to reach; a reach that missed on the
  /// robot is still what they want, and a scripted operator cannot say it
  /// again.
  int reach_retries = 2;
  /// Reach probes: a session never does worse than planning the reach alone.
  /// Before each action the reach is planned from the latest verified state
  /// for `reach_probe_s` (doubling while the state stays the same, back to
  /// this on a new state), as long as probes have had at most
  /// `reach_probe_share` of the session's time; a verified reach ends the
  /// session at once. With one core the probes interleave with the actions.
  /// 0 disables them (and stop_before_reach does: scripted benchmarks time
  /// the operator's actions).
  double reach_probe_s = 3.0;
  double reach_probe_share = 0.5;
  /// Interleaved probes only (`short_blocked_probes`): the probe follows the
  /// source's proposal instead of preceding it. When the source proposes a
  /// push (its straight line is blocked), the probe on a new state drives its
  /// straight paths and samples for at most `blocked_probe_sampling_s` after
  /// them (within reach_probe_s); the next probe on the same state samples for
  /// reach_probe_s, then doubling as before. A proposed reach gets no probe (it
  /// is planned next, from the same state). Why: on bench_real every reach a
  /// probe found but one came from its straight paths (20 of 21; 26 of 26 on
  /// bench), while the sampling after them cost most of the probes' time.
  /// On by default: docs/issue12_measurements.md (quick profile, bench_real and bench).
  bool short_blocked_probes = true;
  double blocked_probe_sampling_s = 0.0;
  /// A short probe drives only the reach's first this many straight paths
  /// (reachGoal: 3 per final yaw, the yaw facing the goal first, then 0; 0:
  /// all 18). Of the 29 reaches straight paths found in the sessions measured
  /// (docs/issue12_measurements.md), every one was among the first 6.
  int blocked_probe_paths = 6;
  /// When the source reconsiders a failed reach (ActionSource::
  /// reconsidersFailedReach: the improved heuristic), its "reach" gets this
  /// budget (doubling after each failed one) instead of all the time left;
  /// a failed attempt goes into the history and the source is asked again.
  /// 0: every reach gets all the time left (the paper).
  double reach_attempt_s = 10.0;
  /// Margins for plans a robot executes (0: the paper's rules). Every plan
  /// keeps the robot this far from the walls, and a straight reach ends with
  /// the goal this far inside the gripper where the shelf allows it (see
  /// reachGoal); success is judged by the plain predicate on the state the
  /// executor reports.
  ExecutionMargins margins;
};

/// What a session is doing, for live displays.
struct SessionProgress {
  std::string phase;      ///< "guidance", "approach", "push", "reach"
  int action_index = 0;   ///< 0-based index of the current proposal
  std::string action;     ///< describe() of the current action
  double phase_elapsed_s = 0.0, phase_budget_s = 0.0;
  double session_elapsed_s = 0.0, session_budget_s = 0.0;
  int proposed_actions = 0, successful_actions = 0;
  double guidance_time_s = 0.0;
};

struct ActionRecord {
  ActionOutcome outcome;
  double guidance_s = 0.0;  ///< time the source took to propose it
  double approach_s = 0.0;
  double push_s = 0.0;
};

struct SessionResult {
  bool success = false;             ///< an exact, verified reach plan was found and executed
  bool reached_reach_action = false;  ///< the source asked to reach (stop_before_reach ends here)
  std::string failure_reason;       ///< "reach:timeout", "out_of_time", "source_exhausted", ...
  double total_time_s = 0.0;        ///< guidance + action planning + reach planning
  double guidance_time_s = 0.0;
  double action_planning_time_s = 0.0;
  double reach_time_s = 0.0;
  int proposed_actions = 0;         ///< push proposals (the final reach is not counted)
  int successful_actions = 0;
  std::vector<ActionRecord> actions;
  /// Every proposal of the source in order, reaches included, with the time
  /// into the session it was made and the source's reason
  /// (ActionSource::lastReason): why the session did what it did.
  struct Proposal {
    double at_s = 0.0;
    std::string action;  ///< describe() of the action, or "none"
    std::string reason;
  };
  std::vector<Proposal> proposals;
  std::map<std::string, int> failures;  ///< "phase:reason" -> count
  int failed_executions = 0;            ///< executions that did not go as planned (stopped, goal missed)
  int reach_probes = 0;                 ///< reach probes planned (GuidedConfig::reach_probe_s)
  double reach_probe_time_s = 0.0;      ///< their planning time (also in reach_time_s)
  bool reached_by_probe = false;        ///< the verified reach came from a probe
  int background_reaches = 0;           ///< reaches started beside the actions (SessionBackends::background_reach)
  double background_reach_time_s = 0.0; ///< their planning time (not in reach_time_s: it ran beside)
  bool reached_by_background = false;   ///< the verified reach came from the background
  long long filtered_proposals = 0;     ///< ActionSource::filteredProposals() at the end
  Plan executed;                        ///< every executed control, in order
  sim::Snapshot final_state;            ///< the state the session ended in
};

/// The paper's Table II classes: "success", "planning_failure" (no plan in
/// time) or "execution_failure" (the session ended because an execution
/// failed: goal not in the gripper, robot hit the shelf, an object left the
/// shelf or tipped). A closed-loop session that re-planned after a failed
/// execution and then ran out of time counts as a planning failure.
std::string outcomeClass(const SessionResult& r);

using SessionProgressFn = std::function<void(const SessionProgress&)>;

/// Where a session plans and executes. The defaults (null) plan in this
/// process and take the verified re-simulation as the executed state; the
/// coordinator plugs in worker processes and the state server.
struct SessionBackends {
  SubproblemSolver* solver = nullptr;
  PlanExecutor* executor = nullptr;
  std::function<bool()> should_stop;  ///< optional: cancels planning and ends the session
  /// Optional: when T_overall started (default: when runGuidedSession is
  /// called). A coordinator passes the instant it started the session, so
  /// that its own waits for the operator end exactly when the session does.
  std::optional<std::chrono::steady_clock::time_point> started = std::nullopt;
  /// Optional: plans the reach from the latest verified state on capacity
  /// of its own while the session plans and executes actions (a spare
  /// worker); when set and available() it replaces the interleaved reach
  /// probes. Used only where probes would be (reach_probe_s > 0, not
  /// stop_before_reach).
  BackgroundReach* background_reach = nullptr;
};

/// Throws InputError naming the first bad setting (what needs no scene).
void validate(const GuidedConfig& config);

/// The seed of one planning call: distinct per action and phase, reproducible.
unsigned subproblemSeed(unsigned session_seed, int action_index, SubproblemKind kind);

/// Throws InputError for a bad configuration; "no plan" is a result.
SessionResult runGuidedSession(const std::shared_ptr<const sim::Scene>& scene,
                               const sim::Snapshot& start, ActionSource& source,
                               const GuidedConfig& config, const SessionProgressFn& progress = {},
                               const SessionBackends& backends = {});

}  // namespace grtc::planner
