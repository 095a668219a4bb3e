// The coordinator's enumerations and their names on the wire and the command
// line ("sim"/"bridge"; session_status_t.state). Inside the coordinator only
// the enums cross function boundaries; the strings appear where a message or
// an option is read or written.
#pragma once

#include <optional>
#include <string_view>

namespace grtc::coordinator {

/// Who executes the session's plans.
enum class ExecutorKind {
  kSim,     ///< grtc-sim: its physics is the planner's
  kBridge,  ///< grtc-bridge on a robot: plans start from observed states
};
std::string_view executorName(ExecutorKind k);  ///< "sim", "bridge"
/// Throws InputError ("--executor: 'X' is neither 'sim' nor 'bridge'").
ExecutorKind parseExecutorKind(std::string_view name);

/// session_status_t.state: waiting for the system, then the planning core's
/// phases, then the outcome.
enum class SessionState { kWaiting, kGuidance, kApproach, kPush, kReach, kExecuting, kSucceeded, kFailed };
/// "waiting", "guidance", "approach", "push", "reach", "executing", "succeeded", "failed".
std::string_view stateName(SessionState s);
/// The state of a planning-core phase name (planner::SessionProgress::phase).
std::optional<SessionState> parseSessionState(std::string_view name);

}  // namespace grtc::coordinator
