// Reading a session's LCM log (SessionLog, lcm-logger): its timeline, per-
// channel statistics, and the deterministic replay of its planning requests.
//
// Every event is decoded with msg::decodeChecked for the type of its channel
// (lcmtypes/README.md): malformed, invalid and duplicate (same channel, sender
// and seq) events are counted and skipped, events on non-GRTC channels are
// counted as unknown. A log may hold anything that was on the bus, fuzz
// included; reading it never trusts a length or a value.
//
// Replanning: every request whose recorded result is a success is solved
// again in this process (planner::solveSubproblem) from the recorded start
// state and seed, in the scene of the logged scene_t whose scene_id the
// request names, and the plan is compared with the recorded one: the same
// number of controls and every value and duration bit-equal.
#pragma once

#include <nlohmann/json.hpp>

#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "grtc/messaging/auth.h"
#include "grtc/messaging/validate.h"
#include "grtc/messaging/convert.h"
#include "grtc_msgs/plan_request_t.hpp"
#include "grtc_msgs/plan_result_t.hpp"

namespace grtc::sim {
class Scene;
}

namespace grtc::replay {

struct ReplanOutcome;

struct ReplayOptions {
  bool replan = false;
  /// Budgets are multiplied by this when replanning (a slower or busier
  /// machine): with the same seed the plan does not depend on the budget,
  /// only whether it is found within it.
  double replan_time_factor = 1.0;
  /// Optional: called after each request is replanned (or found not replannable).
  std::function<void(const ReplanOutcome&)> on_replan;
  /// The lab key the session ran with (grtc-replay --key): events whose tag it
  /// does not verify are counted unauthenticated and not believed, as the live
  /// bus refuses them. Null: tags are not checked.
  std::shared_ptr<const msg::LabKey> key;
};

/// One channel of the log.
struct ChannelStats {
  std::string channel;
  std::string type;  ///< grtc_msgs type name; "" for a channel that is not a GRTC channel
  long long messages = 0;  ///< every event on the channel, bad ones included
  long long malformed = 0, invalid = 0, duplicate = 0;
  long long unauthenticated = 0;  ///< with ReplayOptions::key: no tag, or one the key does not verify
  long long bytes = 0, max_bytes = 0;
  std::string first_problem;  ///< why the first malformed or invalid event was refused
  double meanBytes() const { return messages ? static_cast<double>(bytes) / static_cast<double>(messages) : 0.0; }
};

/// One line of the session's timeline.
struct TimelineEntry {
  double t_s = 0.0;  ///< since the log's first event
  /// "scene", "session", "action", "suggestion", "request", "result", "cancel",
  /// "exec", "exec_status", "worker", "outcome"
  std::string what;
  std::string text;
};

/// A planning request as logged, with the first valid result for its id.
struct RecordedRequest {
  double t_s = 0.0;
  grtc_msgs::plan_request_t request;
  planner::ExecutionMargins margins;  ///< zero unless it came as a margined_plan_request_t
  std::optional<grtc_msgs::plan_result_t> result;
  bool cancelled = false;  ///< a plan_cancel_t named it
};

enum class ReplanStatus { kReproduced, kDiffers, kNotReplanned };
std::string_view replanStatusName(ReplanStatus s);  ///< "reproduced", "differs", "not replanned"

struct ReplanOutcome {
  std::string request_id;
  std::string kind;  ///< "approach", "push", "reach"
  ReplanStatus status = ReplanStatus::kNotReplanned;
  /// kNotReplanned: why ("timeout", "cancelled", "no result", "scene ... not in the log");
  /// kDiffers: how ("12 controls recorded, 11 replanned", "replan failed: timeout", ...).
  std::string reason;
  int recorded_controls = 0;
  int replanned_controls = 0;
  /// Largest |recorded - replanned| over every control value and duration
  /// (when the counts match; 0 means bit-equal).
  double max_abs_diff = 0.0;
  /// Same over the final states (informative: the plan decides the outcome); -1 if not compared.
  double final_state_max_abs_diff = -1.0;
  bool recorded_direct = false, replanned_direct = false;
  double recorded_time_s = 0.0, replan_time_s = 0.0;
};

/// The last session status in the log.
struct SessionOutcome {
  bool seen = false;
  std::string session_id, scene_id, state, source, failure_reason;
  int proposed_actions = 0, successful_actions = 0;
  double session_elapsed_s = 0.0, session_budget_s = 0.0, guidance_time_s = 0.0;
  double t_s = 0.0;  ///< when it was logged
  bool finished() const { return msg::isFinalSessionState(state); }
};

/// The last world state the state server published in the log.
struct FinalWorldState {
  bool seen = false;
  long long state_id = 0;
  bool goal_grasped = false;
  std::string violation;  ///< "" when valid
  double t_s = 0.0;
};

struct ReplayReport {
  std::string path;
  FinalWorldState final_world;
  long long events = 0;  ///< every event read
  long long accepted = 0, malformed = 0, invalid = 0, duplicate = 0, unknown_channel = 0;
  long long unauthenticated = 0;  ///< with ReplayOptions::key (ChannelStats::unauthenticated)
  bool authenticated = false;     ///< tags were checked (a key was given)
  double duration_s = 0.0;  ///< first to last event
  std::vector<ChannelStats> channels;  ///< by channel name
  std::vector<TimelineEntry> timeline;

  struct Scene {
    std::string scene_id, name;
    bool id_matches = true;  ///< scene_id is the FNV-1a of its MJCF
  };
  std::vector<Scene> scenes;
  std::vector<RecordedRequest> requests;  ///< by first appearance, one per request_id
  std::vector<std::string> workers;       ///< by first heartbeat
  long long results = 0, successes = 0, orphan_results = 0, cancels = 0;
  long long exec_requests = 0, exec_done = 0, exec_refused = 0, exec_failed = 0;
  /// GRTC_ACTION_OUTCOME messages (one per proposed push action) and how many say success.
  long long action_outcomes = 0, action_successes = 0;
  SessionOutcome outcome;

  bool replan_requested = false;
  std::vector<ReplanOutcome> replans;  ///< one per request, in request order
  long long count(ReplanStatus s) const;

  /// Without --replan: 0. With it: 0 when every replanned request was
  /// reproduced (at least one), 1 when any differs or none could be replanned.
  int exitCode() const;
};

/// Reads and (optionally) replans the log at `path`. Throws InputError naming
/// the file when it is missing, unreadable or holds no LCM event.
ReplayReport replayLog(const std::string& path, const ReplayOptions& options = {});

/// Re-solves one recorded request (its result a success) in `scene` and
/// compares the plans (replayLog calls it for every such request).
ReplanOutcome replanRequest(const RecordedRequest& recorded, const std::shared_ptr<const sim::Scene>& scene,
                            double time_factor = 1.0);

// Text and JSON forms of a report (grtc-replay prints them).
std::string timelineText(const ReplayReport& r);  ///< one line per entry
std::string statsTable(const ReplayReport& r);    ///< a Markdown table, one row per channel
std::string replanLine(const ReplanOutcome& o);
std::string summaryLine(const ReplayReport& r);
nlohmann::json summaryJson(const ReplayReport& r);

}  // namespace grtc::replay
