#include "propagation_bench.h"

#include <time.h>

#include <algorithm>
#include <vector>

namespace grtc::bench {
namespace {

struct RecordedPropagation {
  sim::Snapshot start;
  sim::Twist twist;
  int steps = 0;
};

// CPU time of this thread: the machine is shared, and wall time would count
// other processes' turns on the core against whichever side ran then.
double threadCpuSeconds() {
  timespec ts{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
  return static_cast<double>(ts.tv_sec) + 1e-9 * static_cast<double>(ts.tv_nsec);
}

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
  const double cpu0 = threadCpuSeconds();
  planner::planRtc(scene, world.snapshot(), planner::reachGoal(), config);
  const double planner_cpu_s = threadCpuSeconds() - cpu0;

  PropagationFigures f;
  f.planner = std::string(planner::plannerName(kind));
  f.propagations = static_cast<long long>(log.size());
  f.planner_cpu_s = planner_cpu_s;

  // The bare loop: restore the recorded start, set the twist, step.
  const mjModel* m = scene->model();
  mjData* d = world.data();
  const int act = scene->robotActuatorAdr();
  // Best of three replays: the bare loop's cost without interference.
  f.raw_cpu_s = 1e300;
  for (int repeat = 0; repeat < 3; ++repeat) {
    f.physics_steps = 0;
    const double t0 = threadCpuSeconds();
    for (const RecordedPropagation& p : log) {
      world.restoreSnapshot(p.start.data());
      d->ctrl[act] = p.twist.vx, d->ctrl[act + 1] = p.twist.vy, d->ctrl[act + 2] = p.twist.wz;
      for (int i = 0; i < p.steps; ++i) mj_step(m, d);
      f.physics_steps += p.steps;
    }
    f.raw_cpu_s = std::min(f.raw_cpu_s, threadCpuSeconds() - t0);
  }
  return f;
}

}  // namespace grtc::bench
