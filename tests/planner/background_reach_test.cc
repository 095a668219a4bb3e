// The reach planned beside the actions (planner/background_reach.h): a real
// session with a real planner on a thread of its own, and a scripted
// background (a stand-in for a spare worker that hands over a real plan when
// the test says) for what depends on timing: preemption, stale plans, the
// guard before a push.
#include <gtest/gtest.h>

#include <atomic>
#include <chrono>

#include "grtc/planner/background_reach.h"
#include "grtc/planner/guided_session.h"
#include "grtc/planner/scripted_source.h"
#include "grtc/sim/world.h"
#include "support/test_scenes.h"

namespace grtc::planner {
namespace {

using Clock = std::chrono::steady_clock;

// The straight reach of this scene works from the start; the source only
// ever pushes the side object.
struct EasyReach {
  std::shared_ptr<const sim::Scene> scene = test::load(test::easyReachSpec(0.25));
  sim::Snapshot start = sim::World(scene).snapshot();
  ScriptedSource pushOnly() const { return ScriptedSource({HighLevelAction::push("side", 1.68, 0.17)}, "push only"); }
  // A verified reach plan from `from`, as a worker would report it.
  PlanResult reachFrom(const sim::Snapshot& from) const {
    Subproblem sub;
    sub.kind = SubproblemKind::kReach;
    sub.start = from;
    sub.config.time_limit_s = 10;
    return solveSubproblem(scene, sub);
  }
};

/// Hands over `plan` (planned from `plan_start`) once `delay_s` after each
/// start(), if `hand_over`; records what the session asked of it.
class ScriptedBackground : public BackgroundReach {
 public:
  ScriptedBackground(sim::Snapshot plan_start, PlanResult plan, double delay_s, bool hand_over = true)
      : plan_start_(std::move(plan_start)), plan_(std::move(plan)), delay_s_(delay_s), hand_over_(hand_over) {}
  bool available() const override { return true; }
  void start(const Subproblem& sub) override {
    ++starts;
    last_start = sub.start;
    started_ = Clock::now();
    taken_ = false;
  }
  bool ready() const override {
    return hand_over_ && starts > 0 && !taken_ &&
           std::chrono::duration<double>(Clock::now() - started_).count() >= delay_s_;
  }
  std::optional<BackgroundPlan> take() override {
    if (!ready()) return std::nullopt;
    taken_ = true;
    ++takes;
    return BackgroundPlan{plan_start_, plan_};
  }
  void stop() override { ++stops; }
  double planningTime() const override { return 0; }

  std::atomic<int> starts{0};
  int takes = 0, stops = 0;
  sim::Snapshot last_start;

 private:
  sim::Snapshot plan_start_;
  PlanResult plan_;
  double delay_s_;
  bool hand_over_;
  Clock::time_point started_ = Clock::now();
  std::atomic<bool> taken_{false};
};

// A real KPIECE reach on a thread of its own finds the reach the source
// never asks for, beside the push.
TEST(BackgroundReach, ThreadedReachFindsTheReachTheSourceNeverAsksFor) {
  EasyReach s;
  ScriptedSource source = s.pushOnly();
  LocalSolver solver(s.scene);
  ThreadedBackgroundReach background(solver);
  GuidedConfig config;
  config.overall_time_s = 30;
  config.seed = 3;
  SessionBackends backends;
  backends.background_reach = &background;
  const SessionResult r = runGuidedSession(s.scene, s.start, source, config, {}, backends);
  ASSERT_TRUE(r.success) << r.failure_reason;
  EXPECT_TRUE(r.reached_by_background);
  EXPECT_FALSE(r.reached_by_probe);
  EXPECT_EQ(r.reach_probes, 0);  // the background replaces the probes
  EXPECT_GE(r.background_reaches, 1);
  EXPECT_GT(r.background_reach_time_s, 0.0);
  sim::World check(s.scene);
  check.restore(r.final_state);
  EXPECT_TRUE(check.goalReached());
}

// A plan found while the action is being planned cancels that planning (the
// approach is sampled here: no straight paths, seconds of KPIECE) and ends
// the session at once.
TEST(BackgroundReach, APlanFoundBesidePreemptsTheActionBeingPlanned) {
  EasyReach s;
  ScriptedSource source = s.pushOnly();
  ScriptedBackground background(s.start, s.reachFrom(s.start), 0.2);
  ASSERT_TRUE(s.reachFrom(s.start).success);
  GuidedConfig config;
  config.overall_time_s = 30;
  config.try_direct = false;
  SessionBackends backends;
  backends.background_reach = &background;
  const auto t0 = Clock::now();
  const SessionResult r = runGuidedSession(s.scene, s.start, source, config, {}, backends);
  const double took = std::chrono::duration<double>(Clock::now() - t0).count();
  ASSERT_TRUE(r.success) << r.failure_reason;
  EXPECT_TRUE(r.reached_by_background);
  EXPECT_EQ(background.takes, 1);
  EXPECT_EQ(background.last_start, s.start);
  ASSERT_EQ(r.actions.size(), 1u);
  EXPECT_FALSE(r.actions[0].outcome.success);
  EXPECT_EQ(r.actions[0].outcome.reason, "preempted_by_reach");
  EXPECT_LT(took, 5.0) << "the approach was not cancelled";
  EXPECT_GE(background.stops, 1);  // the session's end stops it
}

// A plan from a state the session has since left is never executed.
TEST(BackgroundReach, APlanFromAStateSinceLeftIsDropped) {
  EasyReach s;
  ScriptedSource source = s.pushOnly();
  sim::World elsewhere(s.scene);
  elsewhere.restore(s.start);
  sim::Snapshot other = elsewhere.snapshot();
  other[0] += 0.01;  // the robot 1 cm away: another state
  PlanResult plan = s.reachFrom(other);
  ASSERT_TRUE(plan.success);
  ScriptedBackground background(other, plan, 0.5);
  GuidedConfig config;
  config.overall_time_s = 20;
  config.reach_probe_s = 0.2;
  SessionBackends backends;
  backends.background_reach = &background;
  const SessionResult r = runGuidedSession(s.scene, s.start, source, config, {}, backends);
  EXPECT_FALSE(r.success);
  EXPECT_FALSE(r.reached_by_background);
  EXPECT_EQ(r.failure_reason, "source_exhausted");
  EXPECT_GE(background.takes, 1);
  // Every start was from a state the session was in: the start, then after the push.
  EXPECT_GE(background.starts, 2);
  EXPECT_NE(background.last_start, s.start);
}

// A push cannot be undone: before one is executed, the reach beside it has
// had reach_probe_s on the state it leaves.
TEST(BackgroundReach, APushWaitsUntilTheReachBesideHadItsTime) {
  EasyReach s;
  ScriptedSource source = s.pushOnly();
  ScriptedBackground background(s.start, {}, 0.0, /*hand_over=*/false);
  GuidedConfig config;
  config.overall_time_s = 3;  // then the source has nothing more and the wait for the reach runs out
  config.reach_probe_s = 1.0;
  SessionBackends backends;
  backends.background_reach = &background;
  const SessionResult r = runGuidedSession(s.scene, s.start, source, config, {}, backends);
  ASSERT_EQ(r.actions.size(), 1u);
  ASSERT_TRUE(r.actions[0].outcome.success) << r.actions[0].outcome.reason;
  EXPECT_LT(r.actions[0].approach_s + r.actions[0].push_s, 1.0);  // straight paths: fast
  EXPECT_GE(r.total_time_s, 1.0);
  EXPECT_EQ(background.takes, 0);
  EXPECT_EQ(r.failure_reason, "out_of_time");
}

}  // namespace
}  // namespace grtc::planner
