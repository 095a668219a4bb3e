#include "grtc/planner/rtc_planner.h"

#include <fmt/format.h>
#include <ompl/base/PlannerData.h>
#include <ompl/control/SimpleSetup.h>
#include <ompl/control/planners/kpiece/KPIECE1.h>
#include <ompl/control/planners/rrt/RRT.h>
#include <ompl/control/spaces/RealVectorControlSpace.h>
#include <ompl/util/Console.h>
#include <ompl/util/RandomNumbers.h>

#include <chrono>
#include <algorithm>
#include <cmath>
#include <mutex>

#include "grtc/common/errors.h"
#include "grtc/planner/grasp_goal.h"
#include "grtc/sim/grasp.h"
#include "grtc/planner/physics_propagator.h"

namespace grtc::planner {
namespace {

/// OMPL's informational chatter is not ours to print; warnings and errors are,
/// except the one setSeed() logs on every re-seed within a process.
class QuietOmplOutput : public ompl::msg::OutputHandler {
 public:
  void log(const std::string& text, ompl::msg::LogLevel level, const char* filename,
           int line) override {
    if (level < ompl::msg::LOG_WARN) return;
    if (text.find("Random number generation already started") != std::string::npos) return;
    fmt::print(stderr, "OMPL: {} ({}:{})\n", text, filename, line);
  }
};

void quietOmpl() {
  static std::once_flag once;
  std::call_once(once, [] {
    static QuietOmplOutput handler;
    ompl::msg::useOutputHandler(&handler);
    ompl::msg::setLogLevel(ompl::msg::LOG_WARN);
  });
}

}  // namespace

std::string_view plannerName(PlannerKind k) { return k == PlannerKind::kRrt ? "rrt" : "kpiece"; }

std::optional<PlannerKind> parsePlannerKind(std::string_view name) {
  if (name == "rrt") return PlannerKind::kRrt;
  if (name == "kpiece") return PlannerKind::kKpiece;
  return std::nullopt;
}

void validate(const RtcConfig& c) {
  auto positive = requirePositive;
  positive(c.time_limit_s, "time limit");
  positive(c.control_duration_s, "control duration");
  positive(c.bounds.linear_mps, "linear twist bound");
  positive(c.bounds.angular_rps, "angular twist bound");
  positive(c.space.projection_cell_m, "KPIECE cell size");
  if (c.direct_path_limit < 0)
    throw InputError(fmt::format("straight path limit must be at least 0, got {}", c.direct_path_limit));
  if (!(c.sampling_limit_s >= 0))
    throw InputError(fmt::format("sampling time limit must be at least 0 s, got {}", c.sampling_limit_s));
  if (!(c.goal_bias >= 0 && c.goal_bias <= 1))
    throw InputError(fmt::format("goal bias must be in [0, 1], got {}", c.goal_bias));
  validateShelfClearance(c.limits.shelf_clearance_m);
}

void validateShelfClearance(double clearance_m) {
  if (!(clearance_m >= 0 && clearance_m <= kMaxShelfClearanceM))
    throw InputError(fmt::format("shelf clearance must be in [0, {}] m, got {}", kMaxShelfClearanceM, clearance_m));
}

void seedOmpl(unsigned seed) {
  quietOmpl();
  // OMPL treats 0 as 1; shift so that every user seed is distinct.
  ompl::RNG::setSeed(static_cast<std::uint_fast32_t>(seed % 0xFFFFFFFEu) + 1u);
}

GoalSpec reachGoal(const sim::GraspTolerance& margins) {
  GoalSpec spec{[](const ob::SpaceInformationPtr& si, const ob::State* start) -> ob::GoalPtr {
                  return std::make_shared<GraspGoal>(si, start);
                },
                [](const sim::World& w) { return w.goalReached(); },
                {}};
  if (margins.depth_margin_m > 0 || margins.lateral_margin_m > 0)
    spec.direct_preferred = [margins](const sim::World& w) { return w.graspStatus(margins).reached(); };
  spec.direct_paths = [](const sim::World& w) {
    const sim::Scene& scene = w.scene();
    const Pose2 goal = w.objectPose(scene.goalIndex());
    const Pose2 g = w.gripperPose();
    const double facing = std::clamp(std::atan2(goal.y - g.y, goal.x - g.x), -0.5, 0.5);
    std::vector<BasePath> paths;
    const double depth = sim::graspDepthTarget(scene);
    // Out of the shelf first (straight back to just in front of it), for a
    // robot left deep in the clutter by a push.
    const Pose2 out_front = basePoseFor(scene, {scene.shelf().x_min - 0.06, g.y, g.yaw});
    for (double yaw : {facing, 0.0, facing + 0.2, facing - 0.2, 0.4, -0.4}) {
      // Straight to a little past the grasp, or via a pre-grasp 0.12 m short of
      // it: the goal test stops the motion where the object sits in the gripper.
      const double c = std::cos(yaw), s = std::sin(yaw);
      auto at = [&](double d) { return basePoseFor(scene, {goal.x - d * c, goal.y - d * s, yaw}); };
      paths.push_back({at(depth - 0.02)});  // the straight line the heuristic swept
      paths.push_back({at(depth + 0.12), at(depth - 0.02)});
      if (g.x > scene.shelf().x_min) paths.push_back({out_front, at(depth + 0.25), at(depth - 0.02)});
    }
    return paths;
  };
  return spec;
}

Plan drivePath(sim::World& world, const sim::Snapshot& start, const BasePath& path,
               const ControlBounds& bounds, double control_duration_s, const WorldGoalTest& goal,
               bool stop_at_goal) {
  const WorldGoalTest no_stop;
  world.restore(start);
  const double dt = world.model()->opt.timestep;
  Plan plan;
  for (const Pose2& target : path) {
    const Pose2 from = world.robotPose();
    const double dx = target.x - from.x, dy = target.y - from.y;
    const double dyaw = wrapAngle(target.yaw - from.yaw);
    const double needed_s = std::max(std::hypot(dx, dy) / bounds.linear_mps, std::abs(dyaw) / bounds.angular_rps);
    const int controls = std::max(1, static_cast<int>(std::ceil(needed_s / control_duration_s - 1e-9)));
    const double total_s = controls * control_duration_s;
    const sim::Twist twist{dx / total_s, dy / total_s, dyaw / total_s};
    for (int k = 0; k < controls; ++k) {
      const sim::RolloutResult r = world.applyTwistUntil(twist, control_duration_s, stop_at_goal ? goal : no_stop);
      if (!r.valid()) return {};
      plan.controls.push_back(twist);
      plan.durations_s.push_back(r.steps * dt);
      if (r.stopped) return plan;
    }
  }
  return !stop_at_goal && goal(world) ? plan : Plan{};
}

PlanResult planRtc(const std::shared_ptr<const sim::Scene>& scene, const sim::Snapshot& start,
                   const GoalSpec& goal, const RtcConfig& config) {
  validate(config);
  if (static_cast<int>(start.size()) != scene->snapshotSize())
    throw InputError(fmt::format("start snapshot has {} values, scene {} needs {}", start.size(),
                                 scene->label(), scene->snapshotSize()));
  seedOmpl(config.seed);
  // This call's own physics world: straight paths, the planner's propagation
  // and verification all run in it.
  auto world_ptr = std::make_shared<sim::World>(scene, config.limits);
  sim::World& world = *world_ptr;
  world.restore(start);

  // The time limit covers the straight paths too: a reach's can take
  // seconds of physics when they all fail, and T_pushing is wall-clock.
  using Clock = std::chrono::steady_clock;
  const auto t0 = Clock::now();
  auto elapsed = [&] { return std::chrono::duration<double>(Clock::now() - t0).count(); };
  if (config.try_direct && goal.direct_paths) {
    std::vector<const WorldGoalTest*> stops;
    if (goal.direct_preferred) stops.push_back(&goal.direct_preferred);
    stops.push_back(&goal.reached);
    std::vector<BasePath> paths = goal.direct_paths(world);
    if (config.direct_path_limit > 0 && static_cast<int>(paths.size()) > config.direct_path_limit)
      paths.resize(static_cast<size_t>(config.direct_path_limit));
    for (const WorldGoalTest* stop : stops) {
      for (const BasePath& path : paths) {
        if (elapsed() >= config.time_limit_s || (config.should_stop && config.should_stop())) break;
        Plan plan = drivePath(world, start, path, config.bounds, config.control_duration_s, *stop,
                              goal.direct_stops_at_goal);
        if (plan.controls.empty()) continue;
        PlanResult result;
        result.resim = resimulate(world, start, plan, goal.reached);
        if (!result.resim.ok()) continue;
        result.plan = std::move(plan);
        result.success = result.exact = result.verified = result.direct = true;
        result.stats.physics_steps = world.stepCount();
        result.planning_time_s = elapsed();
        return result;
      }
    }
  }

  // Sampling gets what is left of the time limit, capped by sampling_limit_s.
  const double sampling_end = std::min(config.time_limit_s, elapsed() + config.sampling_limit_s);
  if (config.sampling_limit_s <= 0) {
    PlanResult none;
    none.planning_time_s = elapsed();
    none.failure_reason = config.should_stop && config.should_stop() ? "cancelled" : "timeout";
    none.stats.physics_steps = world.stepCount();
    return none;
  }
  StateSpaceConfig space_config = config.space;
  world.restore(start);
  space_config.must_contain.push_back(world.robotPose());
  auto space = std::make_shared<PhysicsStateSpace>(scene, space_config);
  auto controls = std::make_shared<oc::RealVectorControlSpace>(space, 3);
  ob::RealVectorBounds cb(3);
  cb.setLow(0, -config.bounds.linear_mps), cb.setHigh(0, config.bounds.linear_mps);
  cb.setLow(1, -config.bounds.linear_mps), cb.setHigh(1, config.bounds.linear_mps);
  cb.setLow(2, -config.bounds.angular_rps), cb.setHigh(2, config.bounds.angular_rps);
  controls->setBounds(cb);

  auto si = std::make_shared<oc::SpaceInformation>(space, controls);
  auto propagator = std::make_shared<PhysicsPropagator>(si, space, world_ptr, goal.reached);
  if (config.on_propagate) propagator->setObserver(config.on_propagate);
  si->setStatePropagator(propagator);
  si->setStateValidityChecker(std::make_shared<PhysicsValidityChecker>(si));
  // Every control is held for exactly one propagation step of control_duration_s.
  si->setPropagationStepSize(config.control_duration_s);
  si->setMinMaxControlDuration(1, 1);

  oc::SimpleSetup setup(si);
  ob::ScopedState<> start_state(space);
  world.restore(start);
  space->readFromWorld(world, start_state.get(), sim::Violation::kNone);
  setup.setStartState(start_state);
  setup.setGoal(goal.make(si, start_state.get()));

  if (config.planner == PlannerKind::kRrt) {
    auto rrt = std::make_shared<oc::RRT>(si);
    rrt->setGoalBias(config.goal_bias);
    rrt->setIntermediateStates(false);
    setup.setPlanner(rrt);
  } else {
    auto kpiece = std::make_shared<oc::KPIECE1>(si);
    kpiece->setGoalBias(config.goal_bias);
    setup.setPlanner(kpiece);
  }
  setup.setup();

  double next_report = config.progress_period_s;
  bool cancelled = false;
  ob::PlannerTerminationCondition ptc([&] {
    const double e = elapsed();
    if (config.on_progress && e >= next_report) {
      next_report = e + config.progress_period_s;
      config.on_progress({e, config.time_limit_s, propagator->propagations(),
                          propagator->validPropagations()});
    }
    if (config.should_stop && config.should_stop()) cancelled = true;
    return cancelled || e >= sampling_end;
  });
  const ob::PlannerStatus status = setup.solve(ptc);

  PlanResult result;
  result.planning_time_s = elapsed();
  result.exact = status == ob::PlannerStatus::EXACT_SOLUTION;
  result.stats.propagations = propagator->propagations();
  result.stats.valid_propagations = propagator->validPropagations();
  result.stats.physics_steps = world.stepCount();
  ob::PlannerData data(si);
  setup.getPlannerData(data);
  result.stats.tree_vertices = data.numVertices();
  if (setup.getProblemDefinition()->hasSolution())
    result.stats.closest_goal_distance = setup.getProblemDefinition()->getSolutionDifference();
  if (config.on_progress)
    config.on_progress({result.planning_time_s, config.time_limit_s, result.stats.propagations,
                        result.stats.valid_propagations});
  if (!result.exact) {
    result.failure_reason = cancelled                                          ? "cancelled"
                            : status == ob::PlannerStatus::INVALID_START ? "invalid_start"
                                                                         : "timeout";
    return result;
  }

  const oc::PathControl& path = setup.getSolutionPath();
  // Durations from the physics steps each motion really ran: the last one may
  // have stopped early, at the goal.
  const double dt = scene->model()->opt.timestep;
  for (size_t i = 0; i < path.getControlCount(); ++i) {
    result.plan.controls.push_back(twistOf(path.getControl(i)));
    const int steps = PhysicsStateSpace::snapshot(path.getState(i + 1))->steps;
    result.plan.durations_s.push_back(steps > 0 ? steps * dt : path.getControlDuration(i));
  }
  result.resim = resimulate(world, start, result.plan, goal.reached);
  result.verified = result.resim.ok();
  result.success = result.verified;
  if (!result.resim.valid)
    result.failure_reason = fmt::format("verify:{}", sim::violationName(result.resim.violation));
  else if (!result.resim.goal_reached)
    result.failure_reason = "verify:goal_not_reached";
  return result;
}

}  // namespace grtc::planner
