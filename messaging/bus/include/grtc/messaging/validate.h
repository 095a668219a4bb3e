// Field checks for every message type, applied by Bus before any handler sees
// a message: finite numbers, enums in range, counts within limits, lengths of
// strings bounded. Checks that need a scene (known object names, snapshot
// size) are the receiver's. Each returns "" when valid, else what is wrong.
#pragma once

#include <string>
#include <string_view>

#include "grtc_msgs/action_outcome_t.hpp"
#include "grtc_msgs/action_t.hpp"
#include "grtc_msgs/bridge_status_t.hpp"
#include "grtc_msgs/estop_t.hpp"
#include "grtc_msgs/exec_request_t.hpp"
#include "grtc_msgs/exec_status_t.hpp"
#include "grtc_msgs/header_t.hpp"
#include "grtc_msgs/mocap_t.hpp"
#include "grtc_msgs/observed_state_t.hpp"
#include "grtc_msgs/plan_cancel_t.hpp"
#include "grtc_msgs/plan_progress_t.hpp"
#include "grtc_msgs/margined_plan_request_t.hpp"
#include "grtc_msgs/plan_request_t.hpp"
#include "grtc_msgs/plan_result_t.hpp"
#include "grtc_msgs/robot_twist_t.hpp"
#include "grtc_msgs/scene_t.hpp"
#include "grtc_msgs/session_status_t.hpp"
#include "grtc_msgs/worker_heartbeat_t.hpp"
#include "grtc_msgs/world_state_t.hpp"

namespace grtc::msg {

/// Limits on what any message may carry.
struct MessageLimits {
  static constexpr int kMaxSnapshot = 20000;   ///< doubles in a physics snapshot
  static constexpr int kMaxControls = 20000;   ///< controls in one plan
  static constexpr int kMaxObjects = 200;
  static constexpr int kMaxActive = 64;        ///< requests in flight listed in a status
  static constexpr size_t kMaxId = 200;        ///< ids, names, reasons (bytes)
  static constexpr size_t kMaxText = 2000;     ///< free text (action descriptions, paths)
  static constexpr size_t kMaxMjcf = 60000;
  static constexpr double kMaxSeconds = 1e6;   ///< budgets and durations
  static constexpr double kMaxMagnitude = 1e3; ///< poses (m), twists (m/s)
};

/// Identifiers on the wire (sender, session, request, worker, exec and scene
/// ids, object names, hosts, states): at most kMaxId bytes of printable
/// ASCII without spaces (0x21..0x7e), so an id printed anywhere is what it
/// looks like. Free text (reasons, labels, names, paths): bounded, and no
/// control character other than tab and newline (an ESC, a CSI or a carriage
/// return could rewrite an operator's terminal or forge a log line). These
/// say why not ("" when fine).
std::string idProblem(std::string_view s);
std::string textProblem(std::string_view s);

/// `s` safe to print on a terminal or in a log line: control characters
/// (tab and newline included), C1 controls and bytes that are not UTF-8
/// become \xNN; valid UTF-8 otherwise stays. Every string from the wire is
/// printed through this.
std::string printable(std::string_view s);

/// `s` cut to `max` bytes with control characters other than tab and
/// newline replaced by spaces: what a sender puts in a free-text field
/// (an exception's message, say) so that it passes textProblem().
std::string sanitizedText(std::string_view s, size_t max = MessageLimits::kMaxText);

/// A session_status_t.state that is an outcome: "succeeded" or "failed".
inline bool isFinalSessionState(const std::string& state) { return state == "succeeded" || state == "failed"; }

std::string problemIn(const grtc_msgs::header_t& m);
std::string problemIn(const grtc_msgs::scene_t& m);
std::string problemIn(const grtc_msgs::world_state_t& m);
std::string problemIn(const grtc_msgs::action_t& m);
std::string problemIn(const grtc_msgs::action_outcome_t& m);
std::string problemIn(const grtc_msgs::plan_request_t& m);
/// The nested request is checked as if it carried the outer header.
std::string problemIn(const grtc_msgs::margined_plan_request_t& m);
std::string problemIn(const grtc_msgs::plan_progress_t& m);
std::string problemIn(const grtc_msgs::plan_result_t& m);
std::string problemIn(const grtc_msgs::plan_cancel_t& m);
std::string problemIn(const grtc_msgs::worker_heartbeat_t& m);
std::string problemIn(const grtc_msgs::exec_request_t& m);
std::string problemIn(const grtc_msgs::exec_status_t& m);
std::string problemIn(const grtc_msgs::session_status_t& m);
std::string problemIn(const grtc_msgs::observed_state_t& m);
std::string problemIn(const grtc_msgs::estop_t& m);
std::string problemIn(const grtc_msgs::bridge_status_t& m);
std::string problemIn(const grtc_msgs::robot_twist_t& m);
std::string problemIn(const grtc_msgs::mocap_t& m);

}  // namespace grtc::msg
