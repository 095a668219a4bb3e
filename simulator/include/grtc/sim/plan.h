// A plan (a sequence of held twists), its re-simulation, and its JSON file.
//
// Every plan is re-simulated from its start snapshot before anyone calls it a
// success: same step sequence as planning, every step checked, goal tested at
// the end (facts.md: the original never re-checked its results). The file
// format is what later processes exchange; see docs/plan_format.md.
#pragma once

#include <functional>
#include <string>
#include <vector>

#include "grtc/common/motion.h"
#include "grtc/sim/world.h"

namespace grtc::sim {

using grtc::Plan;

/// Planar poses of the robot and every object at one instant.
struct StateRecord {
  double t_s = 0.0;
  Pose2 robot;
  std::vector<Pose2> objects;
};
StateRecord recordState(const World& world);

struct Resimulation {
  bool valid = false;          ///< no rule broken at any physics step
  Violation violation = Violation::kNone;
  int failed_control = -1;     ///< index of the control during which a rule broke
  bool goal_reached = false;   ///< the goal test holds in the final state
  std::vector<StateRecord> states;  ///< start, then after each control
  Snapshot final_state;
  bool ok() const { return valid && goal_reached; }
};

using WorldGoalTest = std::function<bool(const World&)>;

/// Runs `plan` in `world` from `start` (the world is left in the final state).
Resimulation resimulate(World& world, const Snapshot& start, const Plan& plan,
                        const WorldGoalTest& goal);

/// Metadata written with a plan.
struct PlanFileInfo {
  std::string scene;
  std::string planner;
  unsigned seed = 0;
  double planning_time_s = 0.0;
  double timestep_s = 0.0;
};

/// Writes the plan and its re-simulated states; throws InputError if the file
/// cannot be written.
void writePlanFile(const std::string& path, const PlanFileInfo& info, const Plan& plan,
                   const std::vector<StateRecord>& states,
                   const std::vector<std::string>& object_names);

/// Reads the controls of a plan file; throws InputError naming the file and field.
Plan readPlanFile(const std::string& path);

}  // namespace grtc::sim
