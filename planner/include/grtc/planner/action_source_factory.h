// Builds an action source from its command-line name.
#pragma once

#include <memory>
#include <string>

#include "grtc/planner/actions.h"
#include "grtc/planner/straight_line_heuristic.h"

namespace grtc::planner {

/// "scripted:FILE", "heuristic" (the improved straight-line heuristic) or
/// "heuristic-paper" (the paper's Algorithm 2). Throws InputError otherwise,
/// or when the action file cannot be read. A heuristic gets `heuristic`'s
/// settings (its variant set by `spec`).
std::unique_ptr<ActionSource> makeActionSource(const std::string& spec, unsigned seed,
                                               HeuristicConfig heuristic = {});

}  // namespace grtc::planner
