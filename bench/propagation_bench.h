// How much of raw MuJoCo throughput the planners keep (BENCHMARKS.md).
//
// The planner runs for a budget while every propagation it makes (start
// snapshot, twist, steps) is recorded; then exactly those propagations are
// replayed as a bare restore + mj_step loop. The ratio of the two wall times
// is the planner's overhead: nearest neighbours, KPIECE bookkeeping, state
// copies, validity and goal checks at every step.
#pragma once

#include <string>

#include "grtc/planner/rtc_planner.h"

namespace grtc::bench {

struct PropagationFigures {
  std::string planner;
  long long propagations = 0;
  long long physics_steps = 0;
  double planner_wall_s = 0.0;  ///< planning time (everything the planner did)
  double raw_wall_s = 0.0;      ///< the same steps as a bare mj_step loop
  double planner_steps_per_s() const { return physics_steps / planner_wall_s; }
  double raw_steps_per_s() const { return physics_steps / raw_wall_s; }
  double kept_fraction() const { return raw_wall_s / planner_wall_s; }
};

PropagationFigures measurePropagation(const std::string& scene_file, planner::PlannerKind kind,
                                      double budget_s, unsigned seed);

}  // namespace grtc::bench
