// The planner's names for the plan types of the physics library
// (grtc/sim/plan.h: plans, their re-simulation, plan files).
#pragma once

#include "grtc/sim/plan.h"

namespace grtc::planner {

using grtc::Plan;
using sim::PlanFileInfo;
using sim::readPlanFile;
using sim::recordState;
using sim::Resimulation;
using sim::resimulate;
using sim::StateRecord;
using sim::WorldGoalTest;
using sim::writePlanFile;

}  // namespace grtc::planner
