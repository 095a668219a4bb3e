// What the session tools (grtc-guide in-process, grtc-coordinator over LCM)
// print and write about a finished session, in one place so both report alike.
#pragma once

#include <memory>
#include <nlohmann/json.hpp>
#include <string>

#include "grtc/planner/guided_session.h"

namespace grtc::planner {

/// The outcome fields every session tool reports: success, planning_time_s,
/// guidance/action/reach times, proposed and successful actions,
/// failure_reason (null on success), failures, actions, num_controls.
nlohmann::json sessionJson(const SessionResult& r);

/// One object per proposed action: action, success, failed_phase, reason, guidance_s, approach_s, push_s.
nlohmann::json actionsJson(const SessionResult& r);
/// The source's proposals with their reasons (SessionResult::proposals).
nlohmann::json proposalsJson(const SessionResult& r);

/// "  push obj_3 to (1.500, 0.120)      ok (0.3 s)" per proposed action, then the summary
/// line "<outcome>: T s in all (guidance, actions, reach), k of n actions succeeded".
std::string sessionText(const SessionResult& r);

/// Re-simulates the executed plan from `start` and writes it with its states
/// (docs/plan_format.md); nothing when nothing was executed. Written even when
/// the reach failed: it shows where the session left the world.
void writeExecutedPlan(const std::string& path, const std::shared_ptr<const sim::Scene>& scene,
                       const sim::Snapshot& start, const SessionResult& r, const std::string& planner_label,
                       unsigned seed);

}  // namespace grtc::planner
