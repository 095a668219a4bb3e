// Text and JSON forms of a ReplayReport (grtc-replay prints them).
#include <fmt/format.h>

#include <algorithm>

#include "grtc/messaging/validate.h"
#include "grtc/replay/session_replay.h"

namespace grtc::replay {

std::string timelineText(const ReplayReport& r) {
  std::string out;
  for (const TimelineEntry& e : r.timeline) out += fmt::format("{:9.3f} s  {}\n", e.t_s, e.text);
  return out;
}

std::string statsTable(const ReplayReport& r) {
  auto rate = [&](long long n) { return r.duration_s > 0 ? fmt::format("{:.2f}", n / r.duration_s) : std::string("-"); };
  // The unauthenticated column only when tags were checked (--key).
  auto unauth = [&](long long n) { return r.authenticated ? fmt::format(" {} |", n) : std::string(); };
  std::string out = fmt::format("Log {}: {} events over {:.1f} s.\n\n", r.path, r.events, r.duration_s);
  out += fmt::format("| channel | type | messages | malformed | invalid | duplicate |{} bytes | mean B | max B | msg/s |\n",
                     r.authenticated ? " unauthenticated |" : "");
  out += fmt::format("|---|---|--:|--:|--:|--:|{}--:|--:|--:|--:|\n", r.authenticated ? "--:|" : "");
  ChannelStats total;
  for (const ChannelStats& c : r.channels) {
    out += fmt::format("| {} | {} | {} | {} | {} | {} |{} {} | {:.0f} | {} | {} |\n", msg::printable(c.channel),
                       c.type.empty() ? "(unknown)" : c.type, c.messages, c.malformed, c.invalid, c.duplicate,
                       unauth(c.unauthenticated), c.bytes, c.meanBytes(), c.max_bytes, rate(c.messages));
    total.messages += c.messages, total.malformed += c.malformed, total.invalid += c.invalid;
    total.duplicate += c.duplicate, total.unauthenticated += c.unauthenticated, total.bytes += c.bytes;
    total.max_bytes = std::max(total.max_bytes, c.max_bytes);
  }
  out += fmt::format("| all | | {} | {} | {} | {} |{} {} | {:.0f} | {} | {} |\n", total.messages, total.malformed,
                     total.invalid, total.duplicate, unauth(total.unauthenticated), total.bytes, total.meanBytes(),
                     total.max_bytes, rate(total.messages));
  return out;
}

std::string replanLine(const ReplanOutcome& o) {
  switch (o.status) {
    case ReplanStatus::kReproduced:
      return fmt::format("{} ({}): reproduced: {} controls, bit-equal, {}, replanned in {:.2f} s (recorded {:.2f} s)",
                         o.request_id, o.kind, o.replanned_controls, o.replanned_direct ? "direct" : "sampled",
                         o.replan_time_s, o.recorded_time_s);
    case ReplanStatus::kDiffers:
      return fmt::format("{} ({}): DIFFERS: {} (max abs difference {:.3g}; {} controls recorded, {} replanned)",
                         o.request_id, o.kind, o.reason, o.max_abs_diff, o.recorded_controls, o.replanned_controls);
    case ReplanStatus::kNotReplanned: break;
  }
  return fmt::format("{} ({}): not replanned ({})", o.request_id, o.kind, msg::printable(o.reason));
}

std::string summaryLine(const ReplayReport& r) {
  std::string out = fmt::format(
      "log {}: {} events over {:.1f} s ({} malformed, {} invalid, {} duplicate, {} on other channels); {} scenes, "
      "{} requests, {} results ({} successful), {} cancels, {} exec requests, {} workers",
      r.path, r.events, r.duration_s, r.malformed, r.invalid, r.duplicate, r.unknown_channel, r.scenes.size(),
      r.requests.size(), r.results, r.successes, r.cancels, r.exec_requests, r.workers.size());
  if (r.authenticated) out += fmt::format("; tags checked with the lab key: {} unauthenticated, not believed", r.unauthenticated);
  if (r.outcome.seen)
    out += msg::printable(fmt::format("; outcome: {}{}", r.outcome.state,
                                      r.outcome.failure_reason.empty() ? "" : " (" + r.outcome.failure_reason + ")"));
  if (r.final_world.seen)
    out += fmt::format("; final world state {}: goal {}{}", r.final_world.state_id,
                       r.final_world.goal_grasped ? "in the gripper" : "not in the gripper",
                       r.final_world.violation.empty() ? "" : ", " + r.final_world.violation);
  if (r.replan_requested)
    out += fmt::format("; replanned {}: {} reproduced, {} differ, {} not replanned",
                       r.count(ReplanStatus::kReproduced) + r.count(ReplanStatus::kDiffers),
                       r.count(ReplanStatus::kReproduced), r.count(ReplanStatus::kDiffers),
                       r.count(ReplanStatus::kNotReplanned));
  return out;
}

nlohmann::json summaryJson(const ReplayReport& r) {
  using nlohmann::json;
  json channels = json::array();
  for (const ChannelStats& c : r.channels)
    channels.push_back({{"channel", c.channel},
                        {"type", c.type.empty() ? json(nullptr) : json(c.type)},
                        {"messages", c.messages},
                        {"malformed", c.malformed},
                        {"invalid", c.invalid},
                        {"duplicate", c.duplicate},
                        {"unauthenticated", r.authenticated ? json(c.unauthenticated) : json(nullptr)},
                        {"bytes", c.bytes},
                        {"mean_bytes", c.meanBytes()},
                        {"max_bytes", c.max_bytes},
                        {"rate_hz", r.duration_s > 0 ? c.messages / r.duration_s : 0.0},
                        {"first_problem", c.first_problem.empty() ? json(nullptr) : json(c.first_problem)}});
  json scenes = json::array();
  for (const auto& s : r.scenes) scenes.push_back({{"scene_id", s.scene_id}, {"name", s.name}, {"id_matches", s.id_matches}});
  json j = {{"log", r.path},
            {"events", r.events},
            {"duration_s", r.duration_s},
            {"accepted", r.accepted},
            {"malformed", r.malformed},
            {"invalid", r.invalid},
            {"duplicate", r.duplicate},
            {"unauthenticated", r.authenticated ? json(r.unauthenticated) : json(nullptr)},
            {"unknown_channel", r.unknown_channel},
            {"channels", channels},
            {"scenes", scenes},
            {"requests", r.requests.size()},
            {"results", r.results},
            {"successes", r.successes},
            {"orphan_results", r.orphan_results},
            {"cancels", r.cancels},
            {"exec_requests", r.exec_requests},
            {"exec_done", r.exec_done},
            {"exec_refused", r.exec_refused},
            {"exec_failed", r.exec_failed},
            {"workers", r.workers},
            {"outcome", nullptr},
            {"replan", nullptr},
            {"exit_code", r.exitCode()}};
  if (r.final_world.seen)
    j["final_world"] = {{"state_id", r.final_world.state_id},
                        {"goal_grasped", r.final_world.goal_grasped},
                        {"violation", r.final_world.violation}};
  if (r.outcome.seen) {
    const SessionOutcome& o = r.outcome;
    j["outcome"] = {{"session_id", o.session_id},     {"scene_id", o.scene_id},
                    {"state", o.state},               {"finished", o.finished()},
                    {"source", o.source},             {"failure_reason", o.failure_reason},
                    {"proposed_actions", o.proposed_actions}, {"successful_actions", o.successful_actions},
                    {"session_elapsed_s", o.session_elapsed_s}, {"session_budget_s", o.session_budget_s},
                    {"guidance_time_s", o.guidance_time_s}};
  }
  if (r.replan_requested) {
    json requests = json::array();
    for (const ReplanOutcome& o : r.replans)
      requests.push_back({{"request_id", o.request_id},
                          {"kind", o.kind},
                          {"status", replanStatusName(o.status)},
                          {"reason", o.reason},
                          {"recorded_controls", o.recorded_controls},
                          {"replanned_controls", o.replanned_controls},
                          {"max_abs_diff", o.max_abs_diff},
                          {"final_state_max_abs_diff", o.final_state_max_abs_diff},
                          {"recorded_direct", o.recorded_direct},
                          {"replanned_direct", o.replanned_direct},
                          {"recorded_time_s", o.recorded_time_s},
                          {"replan_time_s", o.replan_time_s}});
    j["replan"] = {{"replanned", r.count(ReplanStatus::kReproduced) + r.count(ReplanStatus::kDiffers)},
                   {"reproduced", r.count(ReplanStatus::kReproduced)},
                   {"differs", r.count(ReplanStatus::kDiffers)},
                   {"not_replanned", r.count(ReplanStatus::kNotReplanned)},
                   {"requests", requests}};
  }
  return j;
}

}  // namespace grtc::replay
