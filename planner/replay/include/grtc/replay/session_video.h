// A session log as a video's segments (grtc-replay --video): the session as
// it happened, top-down, between its first and last event.
//
// Executions are re-simulated from the logged world state they started from
// (world_state_t's snapshot, by exec_request_t.start_state_id) with the
// logged controls, at motion speed; the time between executions (guidance,
// planning, verification) is held on the state the world was in, each phase
// of the session status for its share of a pause shortened to at most
// max_pause_s, labelled with what it was and how long it really took. After
// an execution the world shown is the state the executor reported (a
// robot's observed state may differ from the re-simulation: then it jumps).
#pragma once

#include <memory>
#include <string>
#include <vector>

#include "grtc/sim/video.h"

namespace grtc::replay {

struct SessionVideoOptions {
  double max_pause_s = 2.0;  ///< the longest a pause between executions is shown
  double hold_s = 1.5;       ///< the first and the last state are shown this long
};

struct SessionVideo {
  std::shared_ptr<const sim::Scene> scene;
  std::vector<sim::VideoSegment> segments;
  int executions = 0;        ///< executions shown in motion
  int skipped_executions = 0;  ///< refused, or their start state is not in the log
  double session_s = 0.0;    ///< the log's first to last event
  double motion_s = 0.0;     ///< the executions' planned durations
};

/// Reads the log at `path`. Throws InputError naming the file when it is
/// missing, not a log, or holds no scene or no world state of it.
SessionVideo sessionVideo(const std::string& path, const SessionVideoOptions& options = {});

}  // namespace grtc::replay
