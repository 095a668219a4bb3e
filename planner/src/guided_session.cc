#include "grtc/planner/guided_session.h"

#include <fmt/format.h>

#include <chrono>
#include <cmath>
#include <limits>
#include <optional>
#include <thread>

#include "grtc/common/errors.h"
#include "grtc/planner/background_reach.h"
#include "grtc/planner/push_problem.h"

namespace grtc::planner {
namespace {

using Clock = std::chrono::steady_clock;

double secondsSince(Clock::time_point t0) {
  return std::chrono::duration<double>(Clock::now() - t0).count();
}


void append(Plan& to, const Plan& from) {
  to.controls.insert(to.controls.end(), from.controls.begin(), from.controls.end());
  to.durations_s.insert(to.durations_s.end(), from.durations_s.begin(), from.durations_s.end());
}

// The rules plans keep (approach states, retreats, every subproblem).
sim::ValidityLimits planningLimits(const GuidedConfig& config) {
  sim::ValidityLimits limits;
  limits.shelf_clearance_m = config.margins.shelf_clearance_m;
  return limits;
}

class Session {
 public:
  Session(const std::shared_ptr<const sim::Scene>& scene, const sim::Snapshot& start, ActionSource& source,
          const GuidedConfig& config, const SessionProgressFn& progress, const SessionBackends& backends)
      : scene_(scene), world_(scene, planningLimits(config)), source_(source), config_(config), progress_(progress),
        local_solver_(scene), solver_(backends.solver ? *backends.solver : local_solver_),
        executor_(backends.executor ? *backends.executor : predicted_), should_stop_(backends.should_stop),
        background_(config.reach_probe_s > 0 && !config.stop_before_reach ? backends.background_reach : nullptr),
        t0_(backends.started.value_or(Clock::now())) {
    world_.restore(start);
    result_.final_state = start;
  }

  SessionResult run() {
    std::vector<ActionOutcome> history;
    for (int index = 0;; ++index) {
      current_index_ = index;
      if (stopped()) return finish("cancelled");
      if (remaining() <= 0) return finish("out_of_time");
      if (result_.proposed_actions >= config_.max_actions) return finish("max_actions");
      // Interleaved probes with a budget for blocked states go after the
      // guidance: what the source proposes says whether the way looks open.
      const bool probe_after = probesAfterGuidance();
      if (!probe_after)
        if (std::optional<SessionResult> done = reachBeside(index)) return *done;
      if (remaining() <= 0) return finish("out_of_time");
      report("guidance", index, "", 0, 0);
      const auto t_guidance = Clock::now();
      world_.restore(result_.final_state);
      const std::optional<HighLevelAction> action = source_.next(world_, history);
      const double guidance_s = secondsSince(t_guidance);
      result_.guidance_time_s += guidance_s;
      result_.proposals.push_back({elapsed(), action ? describe(*action) : "none", source_.lastReason()});
      if (probe_after) {
        if (std::optional<SessionResult> done = reachBeside(index, action ? &*action : nullptr)) return *done;
        if (remaining() <= 0) return finish("out_of_time");
      }
      if (!action && !stopped() && remaining() > 0)
        if (std::optional<SessionResult> done = awaitBackground(index)) return *done;
      if (!action) return finish(stopped() ? "cancelled" : remaining() <= 0 ? "out_of_time" : "source_exhausted");
      if (backgroundReady()) continue;  // a reach was found while the source thought: taken above
      if (action->isReach()) {
        result_.reached_reach_action = true;
        if (config_.stop_before_reach) return finish("");
        // A bounded attempt when the source can think again after a miss.
        if (config_.reach_attempt_s > 0 && source_.reconsidersFailedReach()) {
          attempt_budget_s_ = attempt_budget_s_ > 0 ? 2.0 * attempt_budget_s_ : config_.reach_attempt_s;
          if (attempt_budget_s_ < remaining()) {
            const ReachAttempt attempt{attempt_budget_s_, subproblemSeed(config_.seed, index, SubproblemKind::kReach),
                                       true, false};
            if (std::optional<SessionResult> done = reach(index, attempt)) return *done;
            ++result_.failures["reach:attempt_timeout"];
            history.push_back({*action, false, "reach", "timeout"});
            continue;
          }
        }
        // Closed loop: a reach that failed in execution is planned again from
        // the observed state, then the source is asked again.
        for (int attempt = 0; attempt <= config_.reach_retries; ++attempt)
          if (std::optional<SessionResult> done = reach(index)) return *done;
        continue;
      }
      ++result_.proposed_actions;
      ActionRecord record;
      record.guidance_s = guidance_s;
      record.outcome = pushAction(*action, index, record);
      if (!terminal_failure_.empty()) {
        result_.actions.push_back(std::move(record));
        return finish("push:execute:" + terminal_failure_);
      }
      if (record.outcome.success)
        ++result_.successful_actions;
      else
        ++result_.failures[record.outcome.failed_phase + ":" + record.outcome.reason];
      history.push_back(record.outcome);
      result_.actions.push_back(std::move(record));
    }
  }

 private:
  double elapsed() const { return secondsSince(t0_); }
  bool stopped() const { return should_stop_ && should_stop_(); }
  double remaining() const { return config_.overall_time_s - elapsed(); }

  void report(const std::string& phase, int index, const std::string& action, double phase_elapsed,
              double phase_budget) {
    if (progress_)
      progress_({phase, index, action, phase_elapsed, phase_budget, elapsed(), config_.overall_time_s,
                 result_.proposed_actions, result_.successful_actions, result_.guidance_time_s});
  }

  Subproblem subproblem(SubproblemKind kind, int index, const HighLevelAction& action, const sim::Snapshot& start,
                        double time_limit_s) {
    Subproblem sub;
    sub.kind = kind;
    sub.action_index = index;
    sub.action = action;
    sub.target_radius_m = action.target_radius_m.value_or(0.5 * config_.target_diameter_m);  // the operator's, else d/2
    sub.start = start;
    const bool reach = kind == SubproblemKind::kReach;
    const double bias = reach ? config_.reach_goal_bias
                              : kind == SubproblemKind::kApproach ? config_.approach_goal_bias : config_.push_goal_bias;
    sub.config = plannerConfig(std::string(subproblemName(kind)), index, time_limit_s,
                               reach ? config_.reach_bounds : config_.push_bounds, bias,
                               reach ? "reach the goal" : describe(action));
    sub.config.seed = subproblemSeed(config_.seed, index, kind);
    sub.config.try_direct = config_.try_direct && !config_.sample_only.count(kind);
    ExecutionMargins margins = config_.margins;
    if (!reach) margins.grasp_depth_margin_m = margins.grasp_lateral_margin_m = 0;  // only a reach grasps
    applyMargins(margins, sub);
    return sub;
  }

  RtcConfig plannerConfig(const std::string& phase, int index, double time_limit_s, const ControlBounds& bounds,
                          double goal_bias, const std::string& action) {
    RtcConfig c;
    c.planner = config_.planner;
    c.time_limit_s = time_limit_s;
    c.control_duration_s = config_.control_duration_s;
    c.bounds = bounds;
    c.goal_bias = goal_bias;
    c.try_direct = config_.try_direct;
    // The subproblem being planned gives way to a reach found beside it.
    c.should_stop = [this] { return stopped() || backgroundReady(); };
    if (progress_)
      c.on_progress = [this, phase, index, action, time_limit_s](const PlanningProgress& p) {
        report(phase, index, action, p.elapsed_s, time_limit_s);
      };
    return c;
  }

  ActionOutcome pushAction(const HighLevelAction& action, int index, ActionRecord& record) {
    ActionOutcome out{action, false, "", ""};
    try {
      validateAction(*scene_, action);
    } catch (const InputError& e) {
      out.failed_phase = "rejected";
      out.reason = e.what();
      return out;
    }
    const int object = scene_->objectIndex(action.object);
    const auto candidates = approachStates(world_, object, action.x, action.y);
    if (candidates.empty()) {
      out.failed_phase = "approach";
      out.reason = "no_approach_state";
      return out;
    }
    const double budget = std::min(config_.pushing_time_s, remaining());
    if (budget <= 0) {
      out.failed_phase = "approach", out.reason = "out_of_time";
      return out;
    }
    const sim::Snapshot start = result_.final_state;
    const double approach_budget = config_.approach_limit_s > 0 ? std::min(budget, config_.approach_limit_s) : budget;
    const PlanResult approach =
        solver_.solve(subproblem(SubproblemKind::kApproach, index, action, start, approach_budget));
    record.approach_s = approach.planning_time_s;
    result_.action_planning_time_s += approach.planning_time_s;
    if (!approach.success) {
      out.failed_phase = "approach", out.reason = failureOf(approach);
      return out;
    }
    // The push starts from the approach state re-simulated, never from
    // whatever a planner's world was left holding.
    double push_budget = budget - approach.planning_time_s;
    if (config_.push_limit_s > 0) push_budget = std::min(push_budget, config_.push_limit_s);
    if (push_budget <= 0) {
      out.failed_phase = "push", out.reason = "timeout";
      return out;
    }
    const PlanResult push =
        solver_.solve(subproblem(SubproblemKind::kPush, index, action, approach.resim.final_state, push_budget));
    record.push_s = push.planning_time_s;
    result_.action_planning_time_s += push.planning_time_s;
    if (!push.success) {
      out.failed_phase = "push", out.reason = failureOf(push);
      return out;
    }
    // Execute both, and the retreat, as one plan. No third simulation: each
    // plan was verified by re-simulation, the push from the approach's
    // re-simulated end state, and snapshots make the chain bit-exact, so the
    // push's end state is the prediction.
    // A push cannot be undone: before it leaves this state, the reach beside
    // it has had at least what a probe would have had on it (usually while
    // the push was planned).
    waitForBackground(index, config_.reach_probe_s);
    if (backgroundReady()) {  // a reach from this very state: no need to push
      out.failed_phase = "push", out.reason = "preempted_by_reach";
      return out;
    }
    Plan all = approach.plan;
    append(all, push.plan);
    sim::Snapshot predicted = push.resim.final_state;
    appendRetreat(all, predicted);
    if (!execute(start, all, predicted, fmt::format("action {}: approach+push", index))) {
      out.failed_phase = "push";
      out.reason = "execute:" + last_execution_failure_;
      return out;
    }
    out.success = true;
    return out;
  }

  // Backs off along the base's -x from `state`; kept (appended to `plan`,
  // `state` advanced) only if every step of it is valid.
  void appendRetreat(Plan& plan, sim::Snapshot& state) {
    if (config_.retreat_m <= 0) return;
    world_.restore(state);
    const double speed = config_.push_bounds.linear_mps;
    const double yaw = world_.robotPose().yaw;
    const Plan back{{{-speed * std::cos(yaw), -speed * std::sin(yaw), 0.0}}, {config_.retreat_m / speed}};
    const Resimulation r = resimulate(world_, state, back, [](const sim::World&) { return true; });
    if (!r.valid) return;
    append(plan, back);
    state = r.final_state;
  }

  // Carries out a verified plan; the session goes on from the state the
  // executor reports (the prediction itself in-process).
  bool execute(const sim::Snapshot& start, const Plan& plan, const sim::Snapshot& predicted,
               const std::string& label) {
    report("executing", current_index_, label, 0, 0);
    ExecutionOutcome done = executor_.execute(start, plan, predicted, label);
    if (!done.state.empty()) result_.final_state = std::move(done.state);
    if (!done.ok) return executionFailed(done.reason);
    append(result_.executed, plan);
    return true;
  }

  // An execution that did not go as planned. The session can go on from the
  // state the executor reports unless the world is now invalid (the robot
  // hit the shelf, an object fell or left the shelf): that ends it.
  bool executionFailed(const std::string& reason) {
    last_execution_failure_ = reason;
    ++result_.failed_executions;
    world_.restore(result_.final_state);
    // A robot nearer the wall than plans keep it is not a failure of the world.
    const sim::Violation v = world_.checkState();
    if (v != sim::Violation::kNone && v != sim::Violation::kRobotNearShelf) terminal_failure_ = std::string(sim::violationName(v));
    else if (isViolationName(reason)) terminal_failure_ = reason;
    return false;
  }

  static bool isViolationName(const std::string& reason) {
    for (sim::Violation v : {sim::Violation::kRobotTouchesShelf, sim::Violation::kObjectLeftShelf,
                             sim::Violation::kObjectTipped, sim::Violation::kPhysicsUnstable})
      if (reason == sim::violationName(v)) return true;
    return false;
  }

  // A subproblem cancelled because a reach was found beside it says so.
  std::string failureOf(const PlanResult& r) const {
    return r.failure_reason == "cancelled" && backgroundReady() ? "preempted_by_reach" : r.failure_reason;
  }

  // The reach beside the actions: on capacity of its own when the backends
  // have it (BackgroundReach), else probes interleaved with the actions.
  // Probes after the guidance (GuidedConfig::short_blocked_probes): only
  // when they interleave (no reach beside the actions).
  bool probesAfterGuidance() const {
    return config_.short_blocked_probes && !(background_ && background_->available());
  }

  // `proposal`: the source's next action when the probe follows the guidance.
  std::optional<SessionResult> reachBeside(int index, const HighLevelAction* proposal = nullptr) {
    if (background_ && !background_->available() && !background_state_.empty()) {
      background_->stop();  // no capacity any more (a worker gone): probes until there is
      background_state_.clear();
    }
    if (!background_ || !background_->available()) return probeReach(index, proposal);
    if (std::optional<SessionResult> done = takeBackground()) return done;
    if (result_.final_state != background_state_) {
      // The latest verified state is new: plan the reach from it, with all
      // the time left, a seed of its own per start.
      background_state_ = result_.final_state;
      ++result_.background_reaches;
      Subproblem sub = subproblem(SubproblemKind::kReach, index, HighLevelAction::reach(), background_state_,
                                  remaining());
      sub.config.seed = subproblemSeed(config_.seed, index, SubproblemKind::kReach) * 2246822519u +
                        static_cast<unsigned>(result_.background_reaches);
      sub.config.should_stop = should_stop_;
      sub.config.on_progress = nullptr;
      background_->start(sub);
      background_started_ = Clock::now();
    }
    return std::nullopt;
  }

  bool backgroundReady() const { return background_ && background_->ready(); }

  // Waits, up to `limit_s` since it started, for the reach planned beside
  // the actions from the session's state (none from another state).
  void waitForBackground(int index, double limit_s) {
    if (!background_ || background_state_ != result_.final_state) return;
    for (;;) {
      const double waited = secondsSince(background_started_);
      if (backgroundReady() || stopped() || remaining() <= 0 || waited >= limit_s) return;
      report("reach", index, "reach (beside the actions)", waited, std::min(limit_s, waited + remaining()));
      std::this_thread::sleep_for(std::chrono::milliseconds(10));
    }
  }

  // The source has nothing more: what is left is the reach alone, beside
  // or not, with the time left.
  std::optional<SessionResult> awaitBackground(int index) {
    waitForBackground(index, std::numeric_limits<double>::infinity());
    return takeBackground();
  }

  // A background plan from the state the session is in, executed as any
  // reach; one from a state since left is dropped.
  std::optional<SessionResult> takeBackground() {
    if (!backgroundReady()) return std::nullopt;
    std::optional<BackgroundPlan> found = background_->take();
    background_state_.clear();  // taken: the next call plans again
    if (!found || found->start != result_.final_state) return std::nullopt;
    return executeReach(found->result, Origin::kBackground);
  }

  // A reach planned from the latest verified state between actions
  // (GuidedConfig::reach_probe_s): the session's result when it succeeded or
  // ended the session, nothing otherwise.
  // With a proposal (probes after the guidance, short_blocked_probes): none
  // before the source's own reach (planned next, from the same state), and a
  // proposed push on a new state gets the straight paths and at most
  // blocked_probe_sampling_s of sampling.
  std::optional<SessionResult> probeReach(int index, const HighLevelAction* proposal = nullptr) {
    if (config_.reach_probe_s <= 0 || config_.stop_before_reach) return std::nullopt;
    if (proposal && proposal->isReach()) return std::nullopt;
    const bool new_state = result_.final_state != probe_state_;
    if (!new_state && result_.reach_probe_time_s > config_.reach_probe_share * elapsed()) return std::nullopt;
    const bool short_probe = new_state && proposal && config_.short_blocked_probes;
    // After a short probe the same state's next one samples for reach_probe_s.
    probe_budget_s_ = new_state ? config_.reach_probe_s : short_budget_ ? config_.reach_probe_s : 2.0 * probe_budget_s_;
    short_budget_ = short_probe;
    const double budget = std::min(probe_budget_s_, remaining());
    if (budget <= 0) return std::nullopt;
    probe_state_ = result_.final_state;
    ++result_.reach_probes;
    // A seed of its own for every probe, reproducible from the session seed;
    // straight paths only on a new state (they are deterministic: on the same
    // state they fail again).
    const ReachAttempt spec{budget,
                            subproblemSeed(config_.seed, index, SubproblemKind::kReach) * 2654435761u +
                                static_cast<unsigned>(result_.reach_probes),
                            new_state, true,
                            short_probe ? config_.blocked_probe_sampling_s : std::numeric_limits<double>::infinity(),
                            short_probe ? config_.blocked_probe_paths : 0};
    return reach(index, spec);
  }

  /// A reach with a budget of its own (a probe, or a bounded attempt at the
  /// source's "reach"): no plan in it does not end the session.
  struct ReachAttempt {
    double budget_s;
    unsigned seed;
    bool try_direct;
    bool probe;
    double sampling_limit_s = std::numeric_limits<double>::infinity();
    int direct_path_limit = 0;
  };

  // The session's result, or nothing when a failed execution leaves time to
  // re-plan (closed loop) or a bounded attempt found no plan.
  std::optional<SessionResult> reach(int index, std::optional<ReachAttempt> attempt = std::nullopt) {
    const bool bounded = attempt.has_value();
    const bool probe = bounded && attempt->probe;
    const double budget = bounded ? attempt->budget_s : remaining();
    if (budget <= 0) return finish("out_of_time");
    Subproblem sub = subproblem(SubproblemKind::kReach, index, HighLevelAction::reach(), result_.final_state, budget);
    if (bounded) {
      sub.config.seed = attempt->seed;
      sub.config.try_direct = sub.config.try_direct && attempt->try_direct;
      sub.config.sampling_limit_s = attempt->sampling_limit_s;
      sub.config.direct_path_limit = attempt->direct_path_limit;
    }
    const PlanResult r = solver_.solve(sub);
    result_.reach_time_s += r.planning_time_s;
    if (probe) result_.reach_probe_time_s += r.planning_time_s;
    if (!r.success && backgroundReady()) return takeBackground();  // found beside this one
    if (!r.success && bounded) return std::nullopt;
    if (!r.success) return finish("reach:" + r.failure_reason);
    return executeReach(r, probe ? Origin::kProbe : Origin::kSource);
  }

  enum class Origin { kSource, kProbe, kBackground };

  // Executes a verified reach plan from the session's state: the session's
  // result, or nothing when a failed execution leaves time to re-plan.
  std::optional<SessionResult> executeReach(const PlanResult& r, Origin origin) {
    result_.reached_by_probe = origin == Origin::kProbe;
    result_.reached_by_background = origin == Origin::kBackground;
    // Executors may run plans in the background: the goal counts once the
    // last execution is confirmed, and only if the world the executor
    // reports has it in the gripper (a robot's can differ from the plan's).
    bool executed = execute(result_.final_state, r.plan, r.resim.final_state, "reach") && settle();
    if (executed) {
      world_.restore(result_.final_state);
      if (world_.goalReached()) {
        result_.success = true;
        return finish("");
      }
      executionFailed("goal_not_grasped");
    }
    const std::string reason = "reach:execute:" + last_execution_failure_;
    if (terminal_failure_.empty() && config_.replan_after_execution && remaining() > 0 && !stopped()) {
      ++result_.failures[reason];
      return std::nullopt;
    }
    return finish(terminal_failure_.empty() ? reason : "reach:execute:" + terminal_failure_);
  }

  bool settle() {
    ExecutionOutcome done = executor_.settle();
    if (!done.state.empty()) result_.final_state = std::move(done.state);
    if (!done.ok) return executionFailed(done.reason);
    return true;
  }

  SessionResult finish(const std::string& reason) {
    if (background_) {
      background_->stop();
      result_.background_reach_time_s = background_->planningTime();
    }
    if (reason.rfind("reach:execute:", 0) != 0) settle();  // end in the state the world is really in
    result_.failure_reason = reason;
    result_.filtered_proposals = source_.filteredProposals();
    result_.total_time_s = elapsed();
    return result_;
  }

  std::shared_ptr<const sim::Scene> scene_;
  sim::World world_;
  ActionSource& source_;
  const GuidedConfig& config_;
  const SessionProgressFn& progress_;
  LocalSolver local_solver_;
  PredictedExecution predicted_;
  SubproblemSolver& solver_;
  PlanExecutor& executor_;
  std::function<bool()> should_stop_;
  BackgroundReach* background_;   ///< null: reach probes interleave instead
  sim::Snapshot background_state_;  ///< the state the background reach plans from
  Clock::time_point background_started_;
  std::string last_execution_failure_;
  std::string terminal_failure_;  ///< the violation a failed execution left the world in
  int current_index_ = 0;
  sim::Snapshot probe_state_;     ///< the state the last reach probe started from
  double probe_budget_s_ = 0.0;   ///< that probe's budget (doubles on the same state)
  bool short_budget_ = false;     ///< that probe was a short one (short_blocked_probes)
  double attempt_budget_s_ = 0.0; ///< the last bounded reach attempt's budget (doubles)
  const Clock::time_point t0_;
  SessionResult result_;
};

}  // namespace

std::string outcomeClass(const SessionResult& r) {
  if (r.success) return "success";
  const std::string& f = r.failure_reason;
  const bool execution = f.rfind("execute:", 0) == 0 || f.find(":execute:") != std::string::npos;
  return execution ? "execution_failure" : "planning_failure";
}

void validate(const GuidedConfig& c) {
  auto positive = requirePositive;
  positive(c.overall_time_s, "overall time limit");
  positive(c.pushing_time_s, "push time limit");
  positive(c.target_diameter_m, "target diameter");
  if (c.max_actions < 1) throw InputError(fmt::format("max actions must be at least 1, got {}", c.max_actions));
  if (c.reach_retries < 0) throw InputError(fmt::format("reach retries must be at least 0, got {}", c.reach_retries));
  if (!(c.reach_attempt_s >= 0))
    throw InputError(fmt::format("reach attempt time must be at least 0 s, got {}", c.reach_attempt_s));
  if (!(c.approach_limit_s >= 0) || !(c.push_limit_s >= 0))
    throw InputError(fmt::format("approach and push limits must be at least 0 s (0: none), got {} and {}",
                                 c.approach_limit_s, c.push_limit_s));
  if (!(c.reach_probe_s >= 0)) throw InputError(fmt::format("reach probe time must be at least 0 s, got {}", c.reach_probe_s));
  if (c.blocked_probe_paths < 0)
    throw InputError(fmt::format("blocked probe straight paths must be at least 0, got {}", c.blocked_probe_paths));
  if (!(c.blocked_probe_sampling_s >= 0))
    throw InputError(fmt::format("blocked probe sampling time must be at least 0 s, got {}", c.blocked_probe_sampling_s));
  if (!(c.reach_probe_share > 0 && c.reach_probe_share <= 1))
    throw InputError(fmt::format("reach probe share must be in (0, 1], got {}", c.reach_probe_share));
  validateShelfClearance(c.margins.shelf_clearance_m);
  // How much grasp margin fits is the scene's gripper's (validateGraspTolerance).
  for (const auto& [value, name] : {std::pair{c.margins.grasp_depth_margin_m, "grasp depth margin"},
                                    std::pair{c.margins.grasp_lateral_margin_m, "grasp lateral margin"}})
    if (!(value >= 0 && value <= 0.05)) throw InputError(fmt::format("{} must be in [0, 0.05] m, got {}", name, value));
}

unsigned subproblemSeed(unsigned session_seed, int action_index, SubproblemKind kind) {
  const unsigned phase = kind == SubproblemKind::kApproach ? 1u : kind == SubproblemKind::kPush ? 2u : 3u;
  return session_seed * 7919u + static_cast<unsigned>(action_index) * 31u + phase;
}

SessionResult runGuidedSession(const std::shared_ptr<const sim::Scene>& scene, const sim::Snapshot& start,
                               ActionSource& source, const GuidedConfig& config,
                               const SessionProgressFn& progress, const SessionBackends& backends) {
  validate(config);
  if (static_cast<int>(start.size()) != scene->snapshotSize())
    throw InputError(fmt::format("start snapshot has {} values, scene {} needs {}", start.size(),
                                 scene->label(), scene->snapshotSize()));
  validateGraspTolerance(*scene, graspToleranceOf(config.margins));
  return Session(scene, start, source, config, progress, backends).run();
}

}  // namespace grtc::planner
