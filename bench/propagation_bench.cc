#include "propagation_bench.h"

#include <chrono>
#include <vector>

namespace grtc::bench {
namespace {

struct RecordedPropagation {
  sim::Snapshot start;
  sim::Twist twist;
  int steps = 0;
};

}  // namespace

PropagationFigures measurePropagation(const std::string& scene_file, planner::PlannerKind kind,
                                      double budget_s, unsigned seed) {
  auto scene = sim::Scene::loadFile(scene_file);
  sim::World world(scene);
  std::vector<RecordedPropagation> log;
  log.reserve(20000);
  const int snapshot_size = scene->snapshotSize();

  planner::RtcConfig config;
  config.planner = kind;
  config.time_limit_s = budget_s;
  config.seed = seed;
  config.on_propagate = [&](const mjtNum* start, const sim::Twist& t, int steps) {
    log.push_back({sim::Snapshot(start, start + snapshot_size), t, steps});
  };
  const planner::PlanResult r = planner::planRtc(scene, world.snapshot(), planner::reachGoal(), config);

  PropagationFigures f;
  f.planner = std::string(planner::plannerName(kind));
  f.propagations = static_cast<long long>(log.size());
  f.planner_wall_s = r.planning_time_s;

  // The bare loop: restore the recorded start, set the twist, step.
  const mjModel* m = scene->model();
  mjData* d = world.data();
  const int act = scene->robotActuatorAdr();
  const auto t0 = std::chrono::steady_clock::now();
  for (const RecordedPropagation& p : log) {
    world.restoreSnapshot(p.start.data());
    d->ctrl[act] = p.twist.vx, d->ctrl[act + 1] = p.twist.vy, d->ctrl[act + 2] = p.twist.wz;
    for (int i = 0; i < p.steps; ++i) mj_step(m, d);
    f.physics_steps += p.steps;
  }
  f.raw_wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return f;
}

}  // namespace grtc::bench
