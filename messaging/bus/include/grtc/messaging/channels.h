// LCM channel names and the project's default bus (lcmtypes/README.md has the
// full table: type, publisher, subscribers, rate).
#pragma once

namespace grtc::msg::channel {

inline constexpr const char* kScene = "GRTC_SCENE";                  // scene_t, grtc-sim
inline constexpr const char* kWorldState = "GRTC_WORLD_STATE";       // world_state_t, grtc-sim
inline constexpr const char* kAction = "GRTC_ACTION";                // action_t, grtc-console
inline constexpr const char* kSuggestion = "GRTC_SUGGESTION";        // action_t, grtc-coordinator
inline constexpr const char* kPlanRequest = "GRTC_PLAN_REQUEST";     // plan_request_t, coordinator
inline constexpr const char* kPlanRequestMargined = "GRTC_PLAN_REQUEST_MARGINED";  // margined_plan_request_t
inline constexpr const char* kPlanProgress = "GRTC_PLAN_PROGRESS";   // plan_progress_t, workers
inline constexpr const char* kPlanResult = "GRTC_PLAN_RESULT";       // plan_result_t, workers
inline constexpr const char* kPlanCancel = "GRTC_PLAN_CANCEL";       // plan_cancel_t, coordinator
inline constexpr const char* kWorkerHeartbeat = "GRTC_WORKER_HEARTBEAT";  // worker_heartbeat_t
inline constexpr const char* kExecRequest = "GRTC_EXEC_REQUEST";     // exec_request_t, coordinator
inline constexpr const char* kExecStatus = "GRTC_EXEC_STATUS";       // exec_status_t, grtc-sim
inline constexpr const char* kSessionStatus = "GRTC_SESSION_STATUS"; // session_status_t, coordinator
inline constexpr const char* kActionOutcome = "GRTC_ACTION_OUTCOME"; // action_outcome_t, coordinator
inline constexpr const char* kObservedState = "GRTC_OBSERVED_STATE"; // observed_state_t, grtc-bridge
inline constexpr const char* kEstop = "GRTC_ESTOP";                  // estop_t, anyone
inline constexpr const char* kBridgeStatus = "GRTC_BRIDGE_STATUS";   // bridge_status_t, grtc-bridge
// The lcm backend's channels to a real robot (defaults; grtc-bridge flags change them).
inline constexpr const char* kRobotTwist = "GRTC_ROBOT_TWIST";       // robot_twist_t, grtc-bridge
inline constexpr const char* kMocap = "GRTC_MOCAP";                  // mocap_t, motion capture

/// Every GRTC channel matches this (session logs record exactly these).
inline constexpr const char* kAllRegex = "GRTC_.*";

}  // namespace grtc::msg::channel
