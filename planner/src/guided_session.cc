#include "grtc/planner/guided_session.h"

#include <fmt/format.h>

#include <chrono>
#include <cmath>

#include "grtc/common/errors.h"
#include "grtc/planner/push_problem.h"

namespace grtc::planner {
namespace {

using Clock = std::chrono::steady_clock;

double secondsSince(Clock::time_point t0) {
  return std::chrono::duration<double>(Clock::now() - t0).count();
}

void validate(const GuidedConfig& c) {
  auto positive = requirePositive;
  positive(c.overall_time_s, "overall time limit");
  positive(c.pushing_time_s, "push time limit");
  positive(c.target_diameter_m, "target diameter");
  if (c.max_actions < 1) throw InputError(fmt::format("max actions must be at least 1, got {}", c.max_actions));
}

/// A distinct, reproducible seed per planning call of a session.
unsigned callSeed(unsigned session_seed, int action_index, int phase) {
  return session_seed * 7919u + static_cast<unsigned>(action_index) * 31u + static_cast<unsigned>(phase);
}

void append(Plan& to, const Plan& from) {
  to.controls.insert(to.controls.end(), from.controls.begin(), from.controls.end());
  to.durations_s.insert(to.durations_s.end(), from.durations_s.begin(), from.durations_s.end());
}

class Session {
 public:
  Session(const std::shared_ptr<const sim::Scene>& scene, const sim::Snapshot& start, ActionSource& source,
          const GuidedConfig& config, const SessionProgressFn& progress)
      : scene_(scene), world_(scene), source_(source), config_(config), progress_(progress) {
    world_.restore(start);
    result_.final_state = start;
  }

  SessionResult run() {
    std::vector<ActionOutcome> history;
    for (int index = 0;; ++index) {
      if (remaining() <= 0) return finish("out_of_time");
      if (result_.proposed_actions >= config_.max_actions) return finish("max_actions");
      report("guidance", index, "", 0, 0);
      const auto t_guidance = Clock::now();
      world_.restore(result_.final_state);
      const std::optional<HighLevelAction> action = source_.next(world_, history);
      const double guidance_s = secondsSince(t_guidance);
      result_.guidance_time_s += guidance_s;
      if (!action) return finish("source_exhausted");
      if (action->isReach()) {
        result_.reached_reach_action = true;
        if (config_.stop_before_reach) return finish("");
        return reach(index);
      }
      ++result_.proposed_actions;
      ActionRecord record;
      record.guidance_s = guidance_s;
      record.outcome = pushAction(*action, index, record);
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
  double remaining() const { return config_.overall_time_s - elapsed(); }

  void report(const std::string& phase, int index, const std::string& action, double phase_elapsed,
              double phase_budget) {
    if (progress_)
      progress_({phase, index, action, phase_elapsed, phase_budget, elapsed(), config_.overall_time_s});
  }

  RtcConfig plannerConfig(const std::string& phase, int index, double time_limit_s, const ControlBounds& bounds,
                          double goal_bias, const std::string& action) {
    RtcConfig c;
    c.planner = config_.planner;
    c.time_limit_s = time_limit_s;
    c.seed = callSeed(config_.seed, index, phase == "approach" ? 1 : phase == "push" ? 2 : 3);
    c.control_duration_s = config_.control_duration_s;
    c.bounds = bounds;
    c.goal_bias = goal_bias;
    c.try_direct = config_.try_direct;
    if (progress_)
      c.on_progress = [this, phase, index, action, time_limit_s](const PlanningProgress& p) {
        report(phase, index, action, p.elapsed_s, time_limit_s);
      };
    return c;
  }

  ActionOutcome pushAction(const HighLevelAction& action, int index, ActionRecord& record) {
    ActionOutcome out{action, false, "", ""};
    const std::string text = describe(action);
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
    const PlanResult approach = planRtc(
        scene_, start, approachGoal(candidates),
        plannerConfig("approach", index, budget, config_.push_bounds, config_.approach_goal_bias, text));
    record.approach_s = approach.planning_time_s;
    result_.action_planning_time_s += approach.planning_time_s;
    if (!approach.success) {
      out.failed_phase = "approach", out.reason = approach.failure_reason;
      return out;
    }
    // The push starts from the approach state re-simulated, never from
    // whatever a planner's world was left holding.
    const double push_budget = budget - approach.planning_time_s;
    if (push_budget <= 0) {
      out.failed_phase = "push", out.reason = "timeout";
      return out;
    }
    const double radius = 0.5 * config_.target_diameter_m;
    const GoalSpec goal = pushGoal(object, action.x, action.y, radius);
    const PlanResult push = planRtc(
        scene_, approach.resim.final_state, goal,
        plannerConfig("push", index, push_budget, config_.push_bounds, config_.push_goal_bias, text));
    record.push_s = push.planning_time_s;
    result_.action_planning_time_s += push.planning_time_s;
    if (!push.success) {
      out.failed_phase = "push", out.reason = push.failure_reason;
      return out;
    }
    // Execute both: one continuous re-simulation from the action's start.
    Plan both = approach.plan;
    append(both, push.plan);
    const Resimulation executed = resimulate(world_, start, both, goal.reached);
    if (!executed.ok()) {
      out.failed_phase = "push";
      out.reason = executed.valid ? "execute:goal_not_reached"
                                  : fmt::format("execute:{}", sim::violationName(executed.violation));
      return out;
    }
    append(result_.executed, both);
    result_.final_state = executed.final_state;
    retreat();
    out.success = true;
    return out;
  }

  // Backs off along the base's -x; kept only if every step of it is valid.
  void retreat() {
    if (config_.retreat_m <= 0) return;
    const double speed = config_.push_bounds.linear_mps;
    const double yaw = world_.robotPose().yaw;
    const Plan back{{{-speed * std::cos(yaw), -speed * std::sin(yaw), 0.0}}, {config_.retreat_m / speed}};
    const Resimulation r = resimulate(world_, result_.final_state, back, [](const sim::World&) { return true; });
    if (!r.valid) return;
    append(result_.executed, back);
    result_.final_state = r.final_state;
  }

  SessionResult reach(int index) {
    const double budget = remaining();
    if (budget <= 0) return finish("out_of_time");
    const PlanResult r = planRtc(scene_, result_.final_state, reachGoal(),
                                 plannerConfig("reach", index, budget, config_.reach_bounds,
                                               config_.reach_goal_bias, "reach the goal"));
    result_.reach_time_s = r.planning_time_s;
    if (!r.success) return finish("reach:" + r.failure_reason);
    append(result_.executed, r.plan);
    result_.final_state = r.resim.final_state;
    result_.success = true;
    return finish("");
  }

  SessionResult finish(const std::string& reason) {
    result_.failure_reason = reason;
    result_.total_time_s = elapsed();
    return result_;
  }

  std::shared_ptr<const sim::Scene> scene_;
  sim::World world_;
  ActionSource& source_;
  const GuidedConfig& config_;
  const SessionProgressFn& progress_;
  const Clock::time_point t0_ = Clock::now();
  SessionResult result_;
};

}  // namespace

SessionResult runGuidedSession(const std::shared_ptr<const sim::Scene>& scene, const sim::Snapshot& start,
                               ActionSource& source, const GuidedConfig& config,
                               const SessionProgressFn& progress) {
  validate(config);
  if (static_cast<int>(start.size()) != scene->snapshotSize())
    throw InputError(fmt::format("start snapshot has {} values, scene {} needs {}", start.size(),
                                 scene->label(), scene->snapshotSize()));
  return Session(scene, start, source, config, progress).run();
}

}  // namespace grtc::planner
