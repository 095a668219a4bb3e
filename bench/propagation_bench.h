// How much of raw MuJoCo throughput the planners keep (BENCHMARKS.md).
//
// The planner runs for a budget while every propagation it makes (start
// snapshot, twist, steps) is recorded; then exactly those propagations are
// replayed as a bare restore + mj_step loop. The ratio of the two CPU times
// is the planner's overhead (thread CPU time, so other load on the machine
// does not count): nearest neighbours, KPIECE bookkeeping, state
// copies, validity and goal checks at every step.
#pragma once

#include <string>

#include "grtc/planner/rtc_planner.h"

namespace grtc::bench {

struct PropagationFigures {
  std::string planner;
  long long propagations = 0;
  long long physics_steps = 0;
  double planner_cpu_s = 0.0;  ///< thread CPU s of the whole planRtc call (set-up, search, verification)
  double raw_cpu_s = 0.0;      ///< thread CPU s of the same steps as a bare loop (best of 3)
  double planner_steps_per_s() const { return physics_steps / planner_cpu_s; }
  double raw_steps_per_s() const { return physics_steps / raw_cpu_s; }
  double kept_fraction() const { return raw_cpu_s / planner_cpu_s; }
};

PropagationFigures measurePropagation(const std::string& scene_file, planner::PlannerKind kind,
                                      double budget_s, unsigned seed);

}  // namespace grtc::bench
