// Named session and heuristic options from one string ("KEY=VALUE+KEY=VALUE"):
// variants of the defaults set by name, e.g. by grtc-bench's
// grtc-heuristic-with:OPTIONS (compared in one run) and grtc-guide --with.
#pragma once

#include <string>

#include "grtc/planner/guided_session.h"
#include "grtc/planner/straight_line_heuristic.h"

namespace grtc::planner {

/// Sets each KEY (a GuidedConfig or HeuristicConfig field, e.g.
/// reach_probe_s, via_front_lines) to its VALUE (a number; booleans 0 or 1).
/// Throws InputError naming `what`, the key and the value for an unknown key,
/// a value that is not a number or settings out of range.
void applyTuningOptions(const std::string& options, HeuristicConfig& hc, GuidedConfig& gc, const std::string& what);

}  // namespace grtc::planner
