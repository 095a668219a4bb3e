// Guided-RTC: action files, action validation, approaching states, sessions.
#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <limits>

#include "grtc/common/errors.h"
#include "grtc/planner/guided_session.h"
#include "grtc/planner/push_problem.h"
#include "grtc/planner/scripted_source.h"
#include "grtc/sim/grasp.h"
#include "support/test_scenes.h"

namespace grtc::planner {
namespace {

/// Goal at the back, one blocker straight in front of it, free space at the left.
sim::SceneSpec blockedSpec() {
  sim::SceneSpec s;
  s.model_name = "blocked";
  s.objects = {sim::cylinderAt("goal", 1.68, -0.047), sim::cylinderAt("blocker", 1.50, -0.047),
               sim::cylinderAt("b2", 1.58, -0.02), sim::cylinderAt("b3", 1.58, -0.12),
               sim::cylinderAt("side", 1.30, 0.20)};
  s.goal_name = "goal";
  return s;
}

std::string writeTemp(const std::string& name, const std::string& text) {
  const std::string path = testing::TempDir() + "/" + name;
  std::ofstream(path) << text;
  return path;
}

TEST(ScriptedSource, ReadsPushesAndReachInOrder) {
  const std::string path = writeTemp("actions_ok.jsonl",
                                     "# recorded session\n"
                                     "{\"action\": \"push\", \"object\": \"blocker\", \"x\": 1.5, \"y\": 0.15}\n"
                                     "\n"
                                     "{\"action\": \"reach\"}\n");
  ScriptedSource source = ScriptedSource::fromFile(path);
  ASSERT_EQ(source.size(), 2u);
  sim::World world(test::load(blockedSpec()));
  const auto first = source.next(world, {});
  ASSERT_TRUE(first.has_value());
  EXPECT_FALSE(first->isReach());
  EXPECT_EQ(first->object, "blocker");
  EXPECT_DOUBLE_EQ(first->y, 0.15);
  EXPECT_TRUE(source.next(world, {})->isReach());
  EXPECT_FALSE(source.next(world, {}).has_value());
  // What formatActions writes, parse reads back.
  const auto again = ScriptedSource::parse(formatActions({*first, HighLevelAction::reach()}), "roundtrip");
  ASSERT_EQ(again.size(), 2u);
  EXPECT_EQ(again[0].object, "blocker");
  EXPECT_DOUBLE_EQ(again[0].x, 1.5);
}

TEST(ScriptedSource, ARadiusIsTheActionsOwnAndRoundTrips) {
  const auto actions = ScriptedSource::parse(
      "{\"action\": \"push\", \"object\": \"blocker\", \"x\": 1.5, \"y\": 0.15, \"radius\": 0.05}\n"
      "{\"action\": \"push\", \"object\": \"side\", \"x\": 1.3, \"y\": 0.1}\n",
      "radius.jsonl");
  ASSERT_EQ(actions.size(), 2u);
  ASSERT_TRUE(actions[0].target_radius_m.has_value());
  EXPECT_DOUBLE_EQ(*actions[0].target_radius_m, 0.05);
  EXPECT_FALSE(actions[1].target_radius_m.has_value()) << "no radius: the session's";
  EXPECT_EQ(describe(actions[0]), "push blocker to (1.500, 0.150) within 0.050 m");
  EXPECT_EQ(describe(actions[1]), "push side to (1.300, 0.100)");
  const auto again = ScriptedSource::parse(formatActions(actions), "roundtrip");
  ASSERT_EQ(again.size(), 2u);
  EXPECT_EQ(again[0].target_radius_m, actions[0].target_radius_m);
  EXPECT_FALSE(again[1].target_radius_m.has_value());
}

TEST(ScriptedSource, RejectsBadFilesNamingFileAndLine) {
  EXPECT_THROW(ScriptedSource::fromFile(testing::TempDir() + "/no_such_actions.jsonl"), InputError);
  auto message = [](const std::string& text) {
    try {
      ScriptedSource::parse(text, "f.jsonl");
    } catch (const InputError& e) {
      return std::string(e.what());
    }
    return std::string("accepted");
  };
  EXPECT_EQ(message("{\"action\": \"reach\"}\nnot json\n"), "action file f.jsonl:2: not a JSON object");
  EXPECT_NE(message("{\"action\": \"push\", \"object\": \"a\", \"x\": 1}\n").find("'y'"), std::string::npos);
  EXPECT_NE(message("{\"action\": \"fly\"}\n").find("unknown action 'fly'"), std::string::npos);
  EXPECT_NE(message("{\"action\": \"push\", \"object\": 3, \"x\": 1, \"y\": 0}\n").find("'object'"),
            std::string::npos);
  EXPECT_EQ(message("{\"action\": \"push\", \"object\": \"a\", \"x\": 1, \"y\": 0, \"radius\": \"big\"}\n"),
            "action file f.jsonl:1: field 'radius' not a number");
  EXPECT_EQ(message("{\"action\": \"push\", \"object\": \"a\", \"x\": 1, \"y\": 0, \"radius\": 0.5}\n"),
            "action file f.jsonl:1: field 'radius' 0.5 m not in 0.02..0.3 m");
  EXPECT_EQ(message("{\"action\": \"push\", \"object\": \"a\", \"x\": 1, \"y\": 0, \"radius\": 0}\n"),
            "action file f.jsonl:1: field 'radius' 0 m not in 0.02..0.3 m");
}

TEST(ValidateAction, RejectsUnknownGoalNonFiniteAndOutside) {
  auto scene = test::load(blockedSpec());
  EXPECT_NO_THROW(validateAction(*scene, HighLevelAction::push("blocker", 1.5, 0.15)));
  EXPECT_NO_THROW(validateAction(*scene, HighLevelAction::reach()));
  EXPECT_THROW(validateAction(*scene, HighLevelAction::push("nope", 1.5, 0.1)), InputError);
  EXPECT_THROW(validateAction(*scene, HighLevelAction::push("goal", 1.5, 0.1)), InputError);
  EXPECT_THROW(validateAction(*scene, HighLevelAction::push("blocker", NAN, 0.1)), InputError);
  EXPECT_THROW(validateAction(*scene, HighLevelAction::push("blocker", 1.5, INFINITY)), InputError);
  EXPECT_THROW(validateAction(*scene, HighLevelAction::push("blocker", 1.5, 0.23)), InputError);  // r counted
  EXPECT_THROW(validateAction(*scene, HighLevelAction::push("blocker", 2.5, 0.0)), InputError);
  // The action's own radius: within the wire's bounds.
  EXPECT_NO_THROW(validateAction(*scene, HighLevelAction::push("blocker", 1.5, 0.15, 0.02)));
  EXPECT_NO_THROW(validateAction(*scene, HighLevelAction::push("blocker", 1.5, 0.15, 0.3)));
  for (double bad : {0.0, 0.019, 0.31, -0.1, double(NAN)})
    EXPECT_THROW(validateAction(*scene, HighLevelAction::push("blocker", 1.5, 0.15, bad)), InputError) << bad;
}

// The push goal's disc is the radius it is given: an object 0.2 m from the
// target is inside a 0.25 m disc and outside the default 0.1 m one.
TEST(PushGoal, TheDiscIsTheGivenRadius) {
  auto scene = test::load(blockedSpec());
  sim::World world(scene);
  const int side = scene->objectIndex("side");
  const Pose2 p = world.objectPose(side);
  EXPECT_TRUE(pushGoal(side, p.x + 0.2, p.y, 0.25).reached(world));
  EXPECT_FALSE(pushGoal(side, p.x + 0.2, p.y, 0.1).reached(world));
  EXPECT_TRUE(pushGoal(side, p.x + 0.09, p.y, 0.1).reached(world));
}

TEST(ApproachStates, InHandHoldsTheObjectSideHasItBesideTheFingers) {
  sim::World world(test::load(blockedSpec()));
  const int blocker = world.scene().objectIndex("blocker");
  const Pose2 o = world.objectPose(blocker);
  // Along +x the in-hand state faces the push; turned 90 deg the arm would
  // cross a side wall, so only the in-hand one is offered. Along +y it is the
  // other way round: the side state at yaw 0 pushes with a finger's outer face.
  auto states = approachStates(world, blocker, o.x + 0.15, o.y);
  ASSERT_EQ(states.size(), 1u);
  EXPECT_EQ(states[0].kind, ApproachState::Kind::kInHand);
  const auto sideways = approachStates(world, blocker, o.x, o.y + 0.2);
  ASSERT_FALSE(sideways.empty());
  EXPECT_EQ(sideways[0].kind, ApproachState::Kind::kSide);
  EXPECT_NEAR(sideways[0].gripper.yaw, 0.0, 1e-9);
  states.insert(states.end(), sideways.begin(), sideways.end());
  bool saw_in_hand = false, saw_side = false;
  for (const ApproachState& s : states) {
    // The object in the gripper frame of the candidate.
    const double dx = o.x - s.gripper.x, dy = o.y - s.gripper.y;
    const double depth = std::cos(s.gripper.yaw) * dx + std::sin(s.gripper.yaw) * dy;
    const double lateral = -std::sin(s.gripper.yaw) * dx + std::cos(s.gripper.yaw) * dy;
    const double r = world.scene().objects()[blocker].footprint_radius_m;
    const sim::GripperGeometry& g = world.scene().gripper();
    if (s.kind == ApproachState::Kind::kInHand) {
      saw_in_hand = true;
      EXPECT_NEAR(depth, 0.055, 1e-9);
      EXPECT_NEAR(lateral, 0.0, 1e-9);
      EXPECT_LE(std::abs(lateral) + r, g.inner_half_gap_m);  // between the fingers
      EXPECT_GT(depth, 0.0);
    } else {
      saw_side = true;
      EXPECT_NEAR(std::abs(lateral), 0.12, 1e-9);  // beside the fingers, not between
      EXPECT_NEAR(depth, 0.0, 1e-9);
      EXPECT_GT(std::abs(lateral) - r, g.inner_half_gap_m + 0.012);  // outside the finger's outer face
    }
    // The robot clears the shelf there.
    sim::World probe(world.scenePtr());
    probe.setRobotPose(s.base);
    EXPECT_NE(probe.checkState(), sim::Violation::kRobotTouchesShelf);
    EXPECT_NEAR(sim::gripperPoseOf(world.scene(), s.base).x, s.gripper.x, 1e-9);
  }
  EXPECT_TRUE(saw_in_hand && saw_side);
}

TEST(ApproachStates, CandidatesNearAWallAreRotatedClear) {
  // An object close to the right wall, pushed along it (+x): the straight
  // in-hand approach would put the right finger against the wall, so it must
  // be rotated about the object.
  sim::SceneSpec spec = blockedSpec();
  spec.objects.push_back(sim::cylinderAt("near_wall", 1.60, -0.29));
  sim::World world(test::load(spec));
  const int index = world.scene().objectIndex("near_wall");
  const Pose2 o = world.objectPose(index);
  const auto states = approachStates(world, index, o.x + 0.15, o.y);
  ASSERT_FALSE(states.empty());
  for (const ApproachState& s : states) {
    sim::World probe(world.scenePtr());
    probe.setRobotPose(s.base);
    EXPECT_NE(probe.checkState(), sim::Violation::kRobotTouchesShelf);
  }
  const bool any_rotated = std::any_of(states.begin(), states.end(),
                                       [](const ApproachState& s) { return s.rotation_rad != 0.0; });
  EXPECT_TRUE(any_rotated);
}

TEST(GuidedSession, RejectedActionsAreRecordedAndTheSessionGoesOn) {
  auto scene = test::load(blockedSpec());
  sim::World world(scene);
  ScriptedSource source({HighLevelAction::push("nope", 1.5, 0.1), HighLevelAction::push("blocker", 1.5, 0.5)},
                        "bad");
  GuidedConfig config;
  config.overall_time_s = 20;
  const SessionResult r = runGuidedSession(scene, world.snapshot(), source, config);
  EXPECT_FALSE(r.success);
  EXPECT_EQ(r.failure_reason, "source_exhausted");
  EXPECT_EQ(r.proposed_actions, 2);
  EXPECT_EQ(r.successful_actions, 0);
  ASSERT_EQ(r.actions.size(), 2u);
  EXPECT_EQ(r.actions[0].outcome.failed_phase, "rejected");
  EXPECT_NE(r.actions[0].outcome.reason.find("unknown object 'nope'"), std::string::npos);
  EXPECT_EQ(r.actions[1].outcome.failed_phase, "rejected");
  EXPECT_EQ(r.failures.at("rejected:" + r.actions[0].outcome.reason), 1);
  EXPECT_TRUE(r.executed.controls.empty());
}

// The blocked scene's session: push the blocker aside, then reach.
GuidedConfig blockedConfig() {
  GuidedConfig config;
  config.overall_time_s = 120;
  config.seed = 1;
  return config;
}
SessionResult runBlocked(const std::shared_ptr<const sim::Scene>& scene, const GuidedConfig& config) {
  ScriptedSource source({HighLevelAction::push("blocker", 1.50, 0.15), HighLevelAction::reach()}, "blocked");
  return runGuidedSession(scene, sim::World(scene).snapshot(), source, config);
}

// Solves in this process and remembers every push subproblem's disc.
class DiscRecordingSolver : public SubproblemSolver {
 public:
  explicit DiscRecordingSolver(std::shared_ptr<const sim::Scene> scene) : local_(std::move(scene)) {}
  PlanResult solve(const Subproblem& sub) override {
    if (sub.kind == SubproblemKind::kPush) push_radii.push_back(sub.target_radius_m);
    return local_.solve(sub);
  }
  std::vector<double> push_radii;

 private:
  LocalSolver local_;
};

// An action's own radius reaches the push problem, and the push succeeds with
// the object inside that (smaller) disc, not merely inside the session's.
TEST(GuidedSession, APushWithItsOwnRadiusEndsInsideThatDisc) {
  auto scene = test::load(blockedSpec());
  const int blocker = scene->objectIndex("blocker");
  for (const std::optional<double> radius : {std::optional<double>(0.04), std::optional<double>()}) {
    ScriptedSource source({HighLevelAction::push("blocker", 1.50, 0.15, radius)}, "one push");
    GuidedConfig config = blockedConfig();
    config.overall_time_s = 60;
    config.pushing_time_s = 20;
    config.reach_probe_s = 0;
    DiscRecordingSolver solver(scene);
    SessionBackends backends;
    backends.solver = &solver;
    const SessionResult r = runGuidedSession(scene, sim::World(scene).snapshot(), source, config, {}, backends);
    ASSERT_EQ(r.actions.size(), 1u);
    ASSERT_TRUE(r.actions[0].outcome.success) << r.actions[0].outcome.failed_phase << ": " << r.actions[0].outcome.reason;
    ASSERT_FALSE(solver.push_radii.empty());
    EXPECT_DOUBLE_EQ(solver.push_radii.back(), radius.value_or(0.5 * config.target_diameter_m));
    sim::World end(scene);
    end.restore(r.final_state);
    const Pose2 p = end.objectPose(blocker);
    EXPECT_LE(std::hypot(p.x - 1.50, p.y - 0.15), radius.value_or(0.1) + 1e-3);
  }
}

TEST(GuidedSession, ScriptedPushThenReachSucceeds) {
  auto scene = test::load(blockedSpec());
  const SessionResult r = runBlocked(scene, blockedConfig());
  ASSERT_TRUE(r.success) << r.failure_reason;
  EXPECT_EQ(r.proposed_actions, 1);
  EXPECT_EQ(r.successful_actions, 1);
  EXPECT_GT(r.reach_time_s, 0.0);
  EXPECT_LE(r.guidance_time_s + r.action_planning_time_s + r.reach_time_s, r.total_time_s + 1e-9);
  // Every proposal is recorded in order with its time (the reach may be found
  // by a probe before the source proposes it).
  ASSERT_GE(r.proposals.size(), 1u);
  EXPECT_EQ(r.proposals[0].action, describe(HighLevelAction::push("blocker", 1.50, 0.15)));
  EXPECT_LE(r.proposals.back().at_s, r.total_time_s);
  if (r.proposals.size() > 1) {
    EXPECT_EQ(r.proposals[1].action, describe(HighLevelAction::reach()));
  }
  // Executing the recorded controls from the start reproduces the session's
  // end: the goal in the gripper.
  sim::World fresh(scene);
  const Resimulation again = resimulate(fresh, fresh.snapshot(), r.executed,
                                        [](const sim::World& w) { return w.goalReached(); });
  EXPECT_TRUE(again.ok());
  EXPECT_EQ(again.final_state, r.final_state);
}

TEST(GuidedSession, MarginsKeepEveryExecutedStateClearAndTheGoalDeepInside) {
  // Margins for a robot: the same session keeps 1 cm from the walls in every
  // state of the executed plan and ends with the goal 8 mm inside the grasp
  // window, 3 mm from its sides.
  auto scene = test::load(blockedSpec());
  GuidedConfig config = blockedConfig();
  config.margins = {0.01, 0.008, 0.003};
  const SessionResult r = runBlocked(scene, config);
  ASSERT_TRUE(r.success) << r.failure_reason;
  sim::ValidityLimits clear;
  clear.shelf_clearance_m = 0.01;
  sim::World strict(scene, clear);
  sim::GraspTolerance deep;
  deep.depth_margin_m = 0.008;
  deep.lateral_margin_m = 0.003;
  const Resimulation again = resimulate(strict, strict.snapshot(), r.executed,
                                        [deep](const sim::World& w) { return w.graspStatus(deep).reached(); });
  EXPECT_TRUE(again.valid) << sim::violationName(again.violation);
  EXPECT_TRUE(again.goal_reached);
  EXPECT_EQ(again.final_state, r.final_state);
}

// A robot whose first reach stops before it moves (as a bridge stops on
// deviation); everything else it carries out as predicted.
class FirstReachStops : public PlanExecutor {
 public:
  ExecutionOutcome execute(const sim::Snapshot& start, const Plan&, const sim::Snapshot& predicted,
                           const std::string& label) override {
    labels.push_back(label);
    if (label == "reach" && !stopped_once) {
      stopped_once = true;
      return {false, "deviation", start};
    }
    return {true, "", predicted};
  }
  std::vector<std::string> labels;
  bool stopped_once = false;
};

TEST(GuidedSession, ClosedLoopPlansAMissedReachAgainWithoutAskingTheSource) {
  // The source says "reach" once (a scripted operator's last word) and the
  // first reach's execution stops. Closed loop, the reach is planned again
  // from the state the robot is in and succeeds; with no retries the source
  // is asked again and has nothing more to say.
  auto scene = test::load(blockedSpec());
  const sim::Snapshot start = sim::World(scene).snapshot();
  GuidedConfig config = blockedConfig();
  config.replan_after_execution = true;
  config.reach_probe_s = 0;  // only the source's reach: this counts its retries
  for (int retries : {2, 0}) {
    config.reach_retries = retries;
    ScriptedSource source({HighLevelAction::push("blocker", 1.50, 0.15), HighLevelAction::reach()}, "blocked");
    FirstReachStops robot;
    SessionBackends backends;
    backends.executor = &robot;
    const SessionResult r = runGuidedSession(scene, start, source, config, {}, backends);
    EXPECT_EQ(r.failed_executions, 1) << retries;
    EXPECT_EQ(r.failures.count("reach:execute:deviation"), 1u) << retries;
    if (retries > 0) {
      EXPECT_TRUE(r.success) << r.failure_reason;
      EXPECT_EQ(robot.labels, (std::vector<std::string>{"action 0: approach+push", "reach", "reach"}));
    } else {
      EXPECT_FALSE(r.success);
      EXPECT_EQ(r.failure_reason, "source_exhausted");
      EXPECT_EQ(robot.labels, (std::vector<std::string>{"action 0: approach+push", "reach"}));
    }
  }
}

// A session never does worse than planning the reach alone: with a source
// that never asks to reach, a probe from the latest state still finds it.
TEST(GuidedSession, ReachProbeFindsTheReachTheSourceNeverAsksFor) {
  auto scene = test::load(test::easyReachSpec(0.25));
  const sim::Snapshot start = sim::World(scene).snapshot();
  GuidedConfig config;
  config.overall_time_s = 30;
  config.seed = 3;
  auto run = [&](double probe_s) {
    ScriptedSource source({HighLevelAction::push("side", 1.50, 0.12)}, "push only");
    config.reach_probe_s = probe_s;
    return runGuidedSession(scene, start, source, config);
  };
  const SessionResult without = run(0);
  EXPECT_FALSE(without.success);
  EXPECT_EQ(without.failure_reason, "source_exhausted");
  EXPECT_EQ(without.reach_probes, 0);

  const SessionResult with = run(3);
  ASSERT_TRUE(with.success) << with.failure_reason;
  EXPECT_TRUE(with.reached_by_probe);
  EXPECT_EQ(with.reach_probes, 1);    // before the first guidance: the straight reach works
  EXPECT_EQ(with.proposed_actions, 0);
  EXPECT_GT(with.reach_probe_time_s, 0.0);
  EXPECT_LE(with.reach_probe_time_s, with.reach_time_s);
  sim::World check(scene);
  check.restore(with.final_state);
  EXPECT_TRUE(check.goalReached());

  // Same seed, same session.
  const SessionResult again = run(3);
  ASSERT_TRUE(again.success);
  EXPECT_EQ(again.executed.controls.size(), with.executed.controls.size());
  EXPECT_EQ(again.final_state, with.final_state);
}

TEST(GuidedSession, ReachProbesStayWithinTheirShareAndBudget) {
  // Blocked: no probe can reach in a short budget; the source's push opens
  // the way. Probes run before each action and never exceed their share.
  auto scene = test::load(blockedSpec());
  GuidedConfig config = blockedConfig();
  config.reach_probe_s = 0.5;
  config.reach_probe_share = 0.5;
  const SessionResult r = runBlocked(scene, config);
  EXPECT_GE(r.reach_probes, 1);
  EXPECT_LE(r.reach_probe_time_s, 0.5 * r.total_time_s + 1.0);  // one probe may start just under the share
  GuidedConfig bad = config;
  bad.reach_probe_share = 0;
  EXPECT_THROW(runBlocked(scene, bad), InputError);
  bad = config;
  bad.reach_probe_s = -1;
  EXPECT_THROW(runBlocked(scene, bad), InputError);
}

// Records the subproblems a session asks for and plans none of them.
class RecordingSolver : public SubproblemSolver {
 public:
  PlanResult solve(const Subproblem& sub) override {
    seen.push_back(sub);
    PlanResult none;
    none.failure_reason = "timeout";
    return none;
  }
  std::vector<Subproblem> seen;
};

// Approaches planned for real, pushes recorded and not planned.
class RealApproachSolver : public SubproblemSolver {
 public:
  explicit RealApproachSolver(std::shared_ptr<const sim::Scene> scene) : local(std::move(scene)) {}
  PlanResult solve(const Subproblem& sub) override {
    if (sub.kind != SubproblemKind::kApproach) return recording.solve(sub);
    approach_time_limits.push_back(sub.config.time_limit_s);
    return local.solve(sub);
  }
  std::vector<double> approach_time_limits;
  LocalSolver local;
  RecordingSolver recording;
};

TEST(GuidedSession, ApproachAndPushLimitsCapTheirPhaseWithinTPushing) {
  auto scene = test::load(blockedSpec());
  std::vector<double> approach_limits;
  auto pushesSeen = [&](double approach_limit, double push_limit) {
    GuidedConfig config = blockedConfig();
    config.reach_probe_s = 0;
    config.pushing_time_s = 10;
    config.approach_limit_s = approach_limit;
    config.push_limit_s = push_limit;
    ScriptedSource source({HighLevelAction::push("blocker", 1.50, 0.15)}, "one push");
    RealApproachSolver solver(scene);
    SessionBackends backends;
    backends.solver = &solver;
    runGuidedSession(scene, sim::World(scene).snapshot(), source, config, {}, backends);
    approach_limits = solver.approach_time_limits;
    return solver.recording.seen;
  };
  const std::vector<Subproblem> capped = pushesSeen(0, 2.5);
  ASSERT_EQ(capped.size(), 1u);
  EXPECT_EQ(capped[0].kind, SubproblemKind::kPush);
  EXPECT_EQ(capped[0].config.time_limit_s, 2.5);
  EXPECT_EQ(approach_limits, std::vector<double>{10.0});
  pushesSeen(4, 0);
  EXPECT_EQ(approach_limits, std::vector<double>{4.0});
  // Without a cap the push gets what the approach left of T_pushing.
  const std::vector<Subproblem> uncapped = pushesSeen(0, 0);
  ASSERT_EQ(uncapped.size(), 1u);
  EXPECT_GT(uncapped[0].config.time_limit_s, 5.0);
  EXPECT_LE(uncapped[0].config.time_limit_s, 10.0);
  GuidedConfig bad = blockedConfig();
  bad.push_limit_s = -1;
  EXPECT_THROW(runBlocked(scene, bad), InputError);
}

TEST(GuidedSession, ShortBlockedProbesFollowTheProposal) {
  auto scene = test::load(blockedSpec());
  GuidedConfig config = blockedConfig();
  config.reach_probe_s = 3.0;
  // A push (rejected: no such object, so the state stays), then nothing.
  auto pushOnly = [&](bool short_probes) {
    config.short_blocked_probes = short_probes;
    ScriptedSource source({HighLevelAction::push("no_such_object", 1.50, 0.15)}, "bad push");
    RecordingSolver solver;
    SessionBackends backends;
    backends.solver = &solver;
    const SessionResult r = runGuidedSession(scene, sim::World(scene).snapshot(), source, config, {}, backends);
    EXPECT_EQ(r.failure_reason, "source_exhausted");
    return solver.seen;
  };
  // Off: a probe of reach_probe_s before each guidance, doubling on the same state.
  const std::vector<Subproblem> before = pushOnly(false);
  ASSERT_EQ(before.size(), 2u);
  EXPECT_EQ(before[0].config.time_limit_s, 3.0);
  EXPECT_TRUE(before[0].config.try_direct);
  EXPECT_EQ(before[0].config.sampling_limit_s, std::numeric_limits<double>::infinity());
  EXPECT_EQ(before[1].config.time_limit_s, 6.0);
  EXPECT_FALSE(before[1].config.try_direct);
  // On: the proposed push makes the new state's probe its straight paths
  // only; the same state's next probe (the source has nothing more) samples
  // for reach_probe_s.
  const std::vector<Subproblem> after = pushOnly(true);
  ASSERT_EQ(after.size(), 2u);
  EXPECT_EQ(after[0].kind, SubproblemKind::kReach);
  EXPECT_TRUE(after[0].config.try_direct);
  EXPECT_EQ(after[0].config.sampling_limit_s, 0.0);
  EXPECT_EQ(after[0].config.direct_path_limit, config.blocked_probe_paths);
  EXPECT_EQ(after[1].config.direct_path_limit, 0);
  EXPECT_EQ(before[0].config.direct_path_limit, 0);
  EXPECT_EQ(after[1].config.time_limit_s, 3.0);
  EXPECT_FALSE(after[1].config.try_direct);
  EXPECT_EQ(after[1].config.sampling_limit_s, std::numeric_limits<double>::infinity());
  config.blocked_probe_sampling_s = 0.5;
  EXPECT_EQ(pushOnly(true)[0].config.sampling_limit_s, 0.5);

  // The source asks to reach at once: no probe in front of it.
  config.overall_time_s = 2;
  auto reachOnly = [&](bool short_probes) {
    config.short_blocked_probes = short_probes;
    ScriptedSource source({HighLevelAction::reach()}, "reach only");
    RecordingSolver solver;
    SessionBackends backends;
    backends.solver = &solver;
    return runGuidedSession(scene, sim::World(scene).snapshot(), source, config, {}, backends).reach_probes;
  };
  EXPECT_EQ(reachOnly(false), 1);
  EXPECT_EQ(reachOnly(true), 0);

  GuidedConfig bad = config;
  bad.blocked_probe_sampling_s = -1;
  EXPECT_THROW(runBlocked(scene, bad), InputError);
  bad = config;
  bad.blocked_probe_paths = -1;
  EXPECT_THROW(runBlocked(scene, bad), InputError);
}

// Reaches first; after a missed reach pushes the blocker; then reaches again.
class ReachFirstSource : public ActionSource {
 public:
  std::optional<HighLevelAction> next(const sim::World&, const std::vector<ActionOutcome>& history) override {
    seen = history;
    if (history.empty()) return HighLevelAction::reach();
    if (history.back().action.isReach()) return HighLevelAction::push("blocker", 1.50, 0.15);
    return HighLevelAction::reach();
  }
  std::string name() const override { return "reach-first"; }
  bool reconsidersFailedReach() const override { return true; }
  std::vector<ActionOutcome> seen;
};

TEST(GuidedSession, ABoundedReachAttemptThatMissesGoesBackToTheSource) {
  auto scene = test::load(blockedSpec());
  GuidedConfig config = blockedConfig();
  config.reach_probe_s = 0;
  config.reach_attempt_s = 0.5;  // the blocked reach is not found this fast
  ReachFirstSource source;
  const SessionResult r = runGuidedSession(scene, sim::World(scene).snapshot(), source, config);
  ASSERT_TRUE(r.success) << r.failure_reason;
  EXPECT_EQ(r.failures.count("reach:attempt_timeout"), 1u);
  EXPECT_EQ(r.successful_actions, 1);
  ASSERT_GE(source.seen.size(), 2u);  // the missed reach, then the push
  EXPECT_TRUE(source.seen[0].action.isReach());
  EXPECT_FALSE(source.seen[0].success);
  EXPECT_EQ(source.seen[0].failed_phase, "reach");

  // A source that does not reconsider gets all the time left at once (the paper).
  config.reach_attempt_s = 0.5;
  config.overall_time_s = 2;
  ScriptedSource scripted({HighLevelAction::reach()}, "reach only");
  const SessionResult paper = runGuidedSession(scene, sim::World(scene).snapshot(), scripted, config);
  EXPECT_EQ(paper.failures.count("reach:attempt_timeout"), 0u);
  EXPECT_NE(paper.failure_reason, "source_exhausted");  // its one reach had all the time
}

TEST(GuidedSession, MarginsOutOfRangeAreRejectedBeforePlanning) {
  auto scene = test::load(blockedSpec());
  sim::World world(scene);
  ScriptedSource source({HighLevelAction::reach()}, "reach");
  GuidedConfig config;
  config.margins.shelf_clearance_m = 0.2;
  EXPECT_THROW(runGuidedSession(scene, world.snapshot(), source, config), InputError);
  config.margins.shelf_clearance_m = 0.0;
  config.margins.grasp_depth_margin_m = 0.03;  // the window is about 2.2 cm each side of its middle
  try {
    runGuidedSession(scene, world.snapshot(), source, config);
    FAIL() << "a 3 cm depth margin was accepted";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("grasp depth margin"), std::string::npos) << e.what();
  }
  config.margins.grasp_depth_margin_m = 0.0;
  config.margins.grasp_lateral_margin_m = -0.001;
  EXPECT_THROW(runGuidedSession(scene, world.snapshot(), source, config), InputError);
}

}  // namespace
}  // namespace grtc::planner

namespace grtc::planner {
namespace {

// The paper's claim in one test: recorded guidance (scenes/guidance/scene_02.jsonl,
// the straight-line heuristic's successful push on that scene) solves a bench
// scene on which KPIECE alone, with the same budget and seed, finds nothing.
// KPIECE's tree is deterministic: it fails even on a machine twice as fast.
TEST(GuidedSession, RecordedGuidanceSolvesWhatDirectPlanningCannot) {
  const std::string dir = GRTC_SOURCE_DIR;
  auto scene = sim::Scene::loadFile(dir + "/scenes/bench/scene_02.xml");
  sim::World world(scene);
  const double budget_s = 30.0;

  RtcConfig direct;
  direct.time_limit_s = budget_s;
  direct.seed = 1;
  const PlanResult alone = planRtc(scene, world.snapshot(), reachGoal(), direct);
  EXPECT_FALSE(alone.success) << "KPIECE alone solved it in " << alone.planning_time_s << " s";

  ScriptedSource source = ScriptedSource::fromFile(dir + "/scenes/guidance/scene_02.jsonl");
  GuidedConfig config;
  config.overall_time_s = budget_s;
  config.seed = 1;
  const SessionResult guided = runGuidedSession(scene, world.snapshot(), source, config);
  ASSERT_TRUE(guided.success) << guided.failure_reason;
  EXPECT_EQ(guided.successful_actions, 1);
  EXPECT_LT(guided.total_time_s, budget_s);
}

}  // namespace
}  // namespace grtc::planner
