#include "grtc/replay/session_replay.h"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <map>
#include <set>
#include <unordered_set>

#include "grtc/common/errors.h"
#include "grtc/messaging/bus.h"
#include "grtc/messaging/channels.h"
#include "grtc/messaging/convert.h"
#include "grtc/messaging/dedup.h"
#include "grtc/messaging/log_bus.h"
#include "grtc/planner/subproblem.h"
#include "grtc/sim/scene.h"

namespace grtc::replay {

namespace ch = msg::channel;
using grtc_msgs::exec_status_t;
using grtc_msgs::plan_request_t;

std::string_view replanStatusName(ReplanStatus s) {
  switch (s) {
    case ReplanStatus::kReproduced: return "reproduced";
    case ReplanStatus::kDiffers: return "differs";
    case ReplanStatus::kNotReplanned: return "not replanned";
  }
  return "?";
}

long long ReplayReport::count(ReplanStatus s) const {
  return std::count_if(replans.begin(), replans.end(), [s](const ReplanOutcome& o) { return o.status == s; });
}

int ReplayReport::exitCode() const {
  if (!replan_requested) return kExitOk;
  const long long reproduced = count(ReplanStatus::kReproduced), differs = count(ReplanStatus::kDiffers);
  return differs == 0 && reproduced > 0 ? kExitOk : kExitNoSolution;
}

namespace {

std::string kindName(int kind) {
  switch (kind) {
    case plan_request_t::KIND_APPROACH: return "approach";
    case plan_request_t::KIND_PUSH: return "push";
    case plan_request_t::KIND_REACH: return "reach";
  }
  return fmt::format("kind {}", kind);
}

std::string plannerName(int planner) {
  return planner == plan_request_t::PLANNER_RRT ? "rrt" : planner == plan_request_t::PLANNER_KPIECE ? "kpiece" : "?";
}

double sum(const std::vector<double>& v) {
  double s = 0;
  for (double x : v) s += x;
  return s;
}

constexpr double kHeartbeatTimeoutS = 2.0;

// One pass over a log: decodes each event for its channel's type and builds the report.
class Reader {
 public:
  Reader(ReplayReport& report, std::shared_ptr<const msg::LabKey> key) : r_(report), key_(std::move(key)) {
    add<grtc_msgs::scene_t>(ch::kScene, &Reader::onScene);
    add<grtc_msgs::world_state_t>(ch::kWorldState, &Reader::onWorldState);
    add<grtc_msgs::action_t>(ch::kAction, &Reader::onAction);
    add<grtc_msgs::action_t>(ch::kSuggestion, &Reader::onAction);
    add<grtc_msgs::plan_request_t>(ch::kPlanRequest, &Reader::onRequest);
    add<grtc_msgs::margined_plan_request_t>(ch::kPlanRequestMargined, &Reader::onMarginedRequest);
    add<grtc_msgs::plan_progress_t>(ch::kPlanProgress, nullptr);
    add<grtc_msgs::plan_result_t>(ch::kPlanResult, &Reader::onResult);
    add<grtc_msgs::plan_cancel_t>(ch::kPlanCancel, &Reader::onCancel);
    add<grtc_msgs::worker_heartbeat_t>(ch::kWorkerHeartbeat, &Reader::onHeartbeat);
    add<grtc_msgs::exec_request_t>(ch::kExecRequest, &Reader::onExecRequest);
    add<grtc_msgs::exec_status_t>(ch::kExecStatus, &Reader::onExecStatus);
    add<grtc_msgs::action_outcome_t>(ch::kActionOutcome, &Reader::onActionOutcome);
    add<grtc_msgs::session_status_t>(ch::kSessionStatus, &Reader::onSessionStatus);
  }

  void read(const msg::RawMessage& e) {
    if (r_.events == 0) first_utime_ = e.recv_utime;
    ++r_.events;
    const double t = static_cast<double>(e.recv_utime - first_utime_) * 1e-6;
    r_.duration_s = std::max(r_.duration_s, t);
    expireWorkers(t);

    const std::string channel(e.channel);
    ChannelStats& cs = stats_[channel];
    cs.channel = channel;
    ++cs.messages;
    const auto size = static_cast<long long>(e.size);
    cs.bytes += size;
    cs.max_bytes = std::max(cs.max_bytes, size);
    auto it = decoders_.find(channel);
    if (it == decoders_.end()) {
      ++r_.unknown_channel;
      return;
    }
    cs.type = it->second.type;
    if (!e.data) {
      ++cs.malformed, ++r_.malformed;
      return;
    }
    if (key_) {
      // As the live bus (auth.h): without a verified tag it is not believed.
      if (const std::string why = msg::authProblem(*key_, channel, e.data, e.size); !why.empty()) {
        if (cs.first_problem.empty()) cs.first_problem = why;
        ++cs.unauthenticated, ++r_.unauthenticated;
        return;
      }
    }
    it->second.decode(*this, e, cs, t);
  }

  void finish() {
    for (auto& [name, cs] : stats_) r_.channels.push_back(cs);
    if (r_.outcome.seen) {
      const SessionOutcome& o = r_.outcome;
      std::string text;
      if (o.finished())
        text = fmt::format("session {} {}{}: actions {} proposed, {} successful; {:.1f} s of {:.0f} s, guidance {:.1f} s",
                           o.session_id, o.state, o.failure_reason.empty() ? "" : " (" + o.failure_reason + ")",
                           o.proposed_actions, o.successful_actions, o.session_elapsed_s, o.session_budget_s,
                           o.guidance_time_s);
      else
        text = fmt::format("session {} did not finish: last state '{}' after {:.1f} s of {:.0f} s", o.session_id,
                           o.state, o.session_elapsed_s, o.session_budget_s);
      r_.timeline.push_back({o.t_s, "outcome", text});
    }
  }

  const std::map<std::string, std::string>& sceneMjcf() const { return mjcf_; }

 private:
  struct Decoder {
    std::string type;
    std::function<void(Reader&, const msg::RawMessage&, ChannelStats&, double)> decode;
  };

  void onWorldState(const grtc_msgs::world_state_t& m, const std::string&, double t) {
    FinalWorldState& w = r_.final_world;
    if (w.seen && m.state_id < w.state_id) return;  // a late copy of an older state
    w = {true, m.state_id, m.goal_grasped != 0, m.violation, t};
  }

  template <class T>
  void add(const char* channel, void (Reader::*handler)(const T&, const std::string& channel, double t)) {
    Decoder d;
    d.type = T::getTypeName();
    d.decode = [handler](Reader& self, const msg::RawMessage& e, ChannelStats& cs, double t) {
      T m;
      std::string why;
      const msg::DecodeStatus status = msg::decodeChecked(e.data, e.size, m, why);
      if (status != msg::DecodeStatus::kOk) {
        if (cs.first_problem.empty()) cs.first_problem = why;
        if (status == msg::DecodeStatus::kMalformed) ++cs.malformed, ++self.r_.malformed;
        else ++cs.invalid, ++self.r_.invalid;
        return;
      }
      // The live bus's rule (dedup.h): a copy, or a late arrival after a newer one.
      if (!self.dedup_.fresh(e.channel, m.header)) {
        ++cs.duplicate, ++self.r_.duplicate;
        return;
      }
      ++self.r_.accepted;
      if (handler) (self.*handler)(m, std::string(e.channel), t);
    };
    decoders_[channel] = std::move(d);
  }

  // Every timeline line holds strings from the wire: escaped once, here (validate.h, printable()).
  void line(double t, const char* what, const std::string& text) { r_.timeline.push_back({t, what, msg::printable(text)}); }

  void onScene(const grtc_msgs::scene_t& m, const std::string&, double t) {
    if (mjcf_.count(m.scene_id)) return;
    mjcf_[m.scene_id] = m.mjcf;
    const bool matches = msg::sceneIdOf(m.mjcf) == m.scene_id;
    r_.scenes.push_back({m.scene_id, m.name, matches});
    line(t, "scene", fmt::format("scene {} (id {}{}), {} bytes of MJCF", m.name, m.scene_id,
                                 matches ? "" : ", does not match its MJCF", m.mjcf.size()));
  }

  void onAction(const grtc_msgs::action_t& m, const std::string& channel, double t) {
    if (!actions_.insert(fmt::format("{}\n{}\n{}", channel, m.header.sender_id, m.action_id)).second) return;
    const bool suggestion = channel == ch::kSuggestion;
    const std::string what = m.kind == grtc_msgs::action_t::KIND_PUSH
                                 ? fmt::format("push {} to ({:.3f}, {:.3f}) within {:.3f} m", m.object, m.target_x,
                                               m.target_y, m.target_radius)
                                 : "reach the goal";
    line(t, suggestion ? "suggestion" : "action",
         fmt::format("{} {} from {}{}: {}{}", suggestion ? "suggestion" : "action", m.action_id, m.header.sender_id,
                     m.session_id.empty() ? "" : " for session " + m.session_id, what,
                     suggestion ? "" : fmt::format(" (chosen in {:.1f} s)", m.guidance_s)));
  }

  void onMarginedRequest(const grtc_msgs::margined_plan_request_t& m, const std::string&, double t) {
    onRequestWith(m.request, msg::marginsOf(m), t);
  }
  void onRequest(const plan_request_t& m, const std::string&, double t) { onRequestWith(m, {}, t); }

  void onRequestWith(const plan_request_t& m, const planner::ExecutionMargins& margins, double t) {
    if (request_index_.count(m.request_id)) return;  // re-sent: requests are idempotent
    request_index_[m.request_id] = r_.requests.size();
    r_.requests.push_back({t, m, margins, std::nullopt, false});
    const std::string target =
        m.kind == plan_request_t::KIND_REACH ? "" : fmt::format(" {} to ({:.3f}, {:.3f})", m.object, m.target_x, m.target_y);
    line(t, "request",
         fmt::format("request {}: {}{} (action {}), worker {}, {} seed {}, budget {:.1f} s{}{}", m.request_id,
                     kindName(m.kind), target, m.action_index, m.worker_id, plannerName(m.planner), m.seed,
                     m.time_limit_s, m.try_direct ? ", try_direct" : "",
                     margins.any() ? ", margins: " + planner::describe(margins) : ""));
  }

  void onResult(const grtc_msgs::plan_result_t& m, const std::string&, double t) {
    ++r_.results;
    if (m.success) ++r_.successes;
    auto it = request_index_.find(m.request_id);
    if (it == request_index_.end()) ++r_.orphan_results;
    else if (!r_.requests[it->second].result) r_.requests[it->second].result = m;
    if (!result_lines_.insert(m.request_id + '\n' + m.worker_id).second) return;
    if (m.success)
      line(t, "result",
           fmt::format("result {} from {}: success in {:.2f} s, {} controls ({:.1f} s of motion), {}", m.request_id,
                       m.worker_id, m.planning_time_s, m.num_controls, sum(m.durations_s),
                       m.direct ? "direct" : "sampled"));
    else
      line(t, "result",
           fmt::format("result {} from {}: failed ({}) after {:.2f} s", m.request_id, m.worker_id,
                       m.failure_reason.empty() ? "no reason given" : m.failure_reason, m.planning_time_s));
  }

  void onActionOutcome(const grtc_msgs::action_outcome_t& m, const std::string&, double t) {
    ++r_.action_outcomes;
    if (m.success) ++r_.action_successes;
    line(t, "outcome",
         fmt::format("action {} ({}): {}", m.action_index, m.action,
                     m.success ? "done" : fmt::format("failed in {}: {}", m.failed_phase, m.reason)));
  }

  void onCancel(const grtc_msgs::plan_cancel_t& m, const std::string&, double t) {
    if (auto it = request_index_.find(m.request_id); it != request_index_.end())
      r_.requests[it->second].cancelled = true;
    if (!cancels_.insert(m.request_id + '\n' + m.worker_id).second) return;
    ++r_.cancels;
    line(t, "cancel", fmt::format("cancel {}{}{}", m.request_id, m.worker_id.empty() ? "" : " (worker " + m.worker_id + ")",
                                  m.reason.empty() ? "" : ": " + m.reason));
  }

  void onHeartbeat(const grtc_msgs::worker_heartbeat_t& m, const std::string&, double t) {
    auto [it, fresh] = workers_.try_emplace(m.worker_id, Liveness{t, true});
    if (fresh) {
      r_.workers.push_back(m.worker_id);
      line(t, "worker", fmt::format("worker {} appears (host {}, pid {})", m.worker_id, m.host, m.pid));
    } else if (!it->second.alive) {
      line(t, "worker", fmt::format("worker {} reappears", m.worker_id));
    }
    it->second = {t, true};
  }

  void expireWorkers(double t) {
    std::vector<std::pair<double, std::string>> gone;
    for (auto& [id, w] : workers_)
      if (w.alive && t - w.last_t > kHeartbeatTimeoutS) {
        w.alive = false;
        gone.emplace_back(w.last_t + kHeartbeatTimeoutS, id);
      }
    std::sort(gone.begin(), gone.end());
    for (auto& [when, id] : gone)
      line(when, "worker", fmt::format("worker {} disappears (no heartbeat for {:.0f} s)", id, kHeartbeatTimeoutS));
  }

  void onExecRequest(const grtc_msgs::exec_request_t& m, const std::string&, double t) {
    if (!execs_.insert(m.exec_id).second) return;
    ++r_.exec_requests;
    line(t, "exec",
         fmt::format("exec {}{}: {} controls ({:.1f} s of motion), from state {}", m.exec_id,
                     m.label.empty() ? "" : " (" + m.label + ")", m.num_controls, sum(m.durations_s),
                     m.start_state_id));
  }

  void onExecStatus(const exec_status_t& m, const std::string&, double t) {
    if (m.state == exec_status_t::STATE_RUNNING || !exec_final_.insert(m.exec_id).second) return;
    std::string text;
    switch (m.state) {
      case exec_status_t::STATE_DONE:
        ++r_.exec_done;
        text = fmt::format("exec {} done: {}/{} controls, now state {}", m.exec_id, m.controls_done, m.controls_total,
                           m.result_state_id);
        break;
      case exec_status_t::STATE_REFUSED:
        ++r_.exec_refused;
        text = fmt::format("exec {} refused: {}", m.exec_id, m.reason);
        break;
      default:
        ++r_.exec_failed;
        text = fmt::format("exec {} failed after {}/{} controls: {} (now state {})", m.exec_id, m.controls_done,
                           m.controls_total, m.reason, m.result_state_id);
    }
    line(t, "exec_status", text);
  }

  void onSessionStatus(const grtc_msgs::session_status_t& m, const std::string&, double t) {
    const std::string key = fmt::format("{}\n{}\n{}", m.state, m.action_index, m.action);
    auto [it, fresh] = sessions_.try_emplace(m.session_id, key);
    const std::string action = m.action.empty() ? "" : fmt::format(", action {}: {}", m.action_index, m.action);
    if (fresh)
      line(t, "session",
           fmt::format("session {} ({}, scene {}, budget {:.0f} s): {}{}", m.session_id,
                       m.source.empty() ? "no source" : m.source, m.scene_id, m.session_budget_s, m.state, action));
    else if (it->second != key)
      line(t, "session", fmt::format("session {}: {}{}{}", m.session_id, m.state, action,
                                     m.failure_reason.empty() ? "" : " (" + m.failure_reason + ")"));
    it->second = key;
    SessionOutcome& o = r_.outcome;
    o = {true, m.session_id, m.scene_id, m.state, m.source, m.failure_reason, m.proposed_actions,
         m.successful_actions, m.session_elapsed_s, m.session_budget_s, m.guidance_time_s, t};
  }

  struct Liveness {
    double last_t = 0;
    bool alive = true;
  };

  ReplayReport& r_;
  std::shared_ptr<const msg::LabKey> key_;  ///< null: tags not checked
  int64_t first_utime_ = 0;
  std::map<std::string, Decoder> decoders_;
  std::map<std::string, ChannelStats> stats_;
  msg::Deduplicator dedup_;
  std::map<std::string, std::string> mjcf_;
  std::set<std::string> actions_, result_lines_, cancels_, execs_, exec_final_;
  std::map<std::string, size_t> request_index_;
  std::map<std::string, Liveness> workers_;
  std::map<std::string, std::string> sessions_;  ///< last (state, action) per session
};

ReplanOutcome notReplanned(const RecordedRequest& rec, std::string reason) {
  ReplanOutcome o;
  o.request_id = rec.request.request_id;
  o.kind = kindName(rec.request.kind);
  o.reason = std::move(reason);
  if (rec.result) {
    o.recorded_controls = rec.result->num_controls;
    o.recorded_direct = rec.result->direct;
    o.recorded_time_s = rec.result->planning_time_s;
  }
  return o;
}

double maxAbsDiff(const std::vector<double>& a, const std::vector<double>& b) {
  double d = 0;
  for (size_t i = 0; i < a.size() && i < b.size(); ++i) d = std::max(d, std::fabs(a[i] - b[i]));
  return d;
}

}  // namespace

ReplanOutcome replanRequest(const RecordedRequest& rec, const std::shared_ptr<const sim::Scene>& scene,
                            double time_factor) {
  ReplanOutcome o = notReplanned(rec, "");
  if (!rec.result || !rec.result->success) {
    o.reason = !rec.result ? (rec.cancelled ? "cancelled, no result" : "no result")
                           : rec.result->failure_reason.empty() ? "failed" : rec.result->failure_reason;
    return o;
  }
  planner::Subproblem sub;
  try {
    sub = msg::subproblemOf(rec.request, *scene);
    planner::applyMargins(rec.margins, sub);
  } catch (const InputError& e) {
    o.reason = e.what();
    return o;
  }
  sub.config.time_limit_s *= time_factor;
  planner::PlanResult replanned;
  try {
    replanned = planner::solveSubproblem(scene, sub);
  } catch (const InputError& e) {
    o.reason = e.what();
    return o;
  } catch (const std::exception& e) {
    o.status = ReplanStatus::kDiffers;
    o.reason = fmt::format("replanning threw: {}", e.what());
    return o;
  }
  o.replanned_controls = static_cast<int>(replanned.plan.controls.size());
  o.replanned_direct = replanned.direct;
  o.replan_time_s = replanned.planning_time_s;
  o.status = ReplanStatus::kDiffers;
  if (!replanned.success) {
    o.reason = fmt::format("replan failed: {}", replanned.failure_reason);
    return o;
  }
  const planner::Plan recorded = msg::takePlan(*rec.result);
  if (recorded.controls.size() != replanned.plan.controls.size()) {
    o.reason = fmt::format("{} controls recorded, {} replanned", recorded.controls.size(),
                           replanned.plan.controls.size());
    return o;
  }
  bool equal = recorded.durations_s == replanned.plan.durations_s;
  double diff = maxAbsDiff(recorded.durations_s, replanned.plan.durations_s);
  for (size_t i = 0; i < recorded.controls.size(); ++i) {
    const sim::Twist &a = recorded.controls[i], &b = replanned.plan.controls[i];
    equal = equal && a.vx == b.vx && a.vy == b.vy && a.wz == b.wz;
    diff = std::max({diff, std::fabs(a.vx - b.vx), std::fabs(a.vy - b.vy), std::fabs(a.wz - b.wz)});
  }
  o.max_abs_diff = diff;
  const auto& final_recorded = rec.result->final_state;
  if (final_recorded.size() == replanned.resim.final_state.size())
    o.final_state_max_abs_diff = maxAbsDiff(final_recorded, replanned.resim.final_state);
  if (equal) {
    o.status = ReplanStatus::kReproduced;
  } else {
    o.reason = "control values or durations differ";
  }
  return o;
}

ReplayReport replayLog(const std::string& path, const ReplayOptions& options) {
  std::error_code ec;
  if (!std::filesystem::exists(path, ec)) throw InputError(fmt::format("log {}: no such file", path));
  if (!std::filesystem::is_regular_file(path, ec)) throw InputError(fmt::format("log {}: not a regular file", path));
  msg::LogBus log(path);

  ReplayReport report;
  report.path = path;
  report.replan_requested = options.replan;
  report.authenticated = options.key != nullptr;
  Reader reader(report, options.key);
  {
    const msg::Subscription every = log.subscribe(".*", [&reader](const msg::RawMessage& e) { reader.read(e); });
    while (log.handle(0) > 0) {
    }
  }
  if (report.events == 0) throw InputError(fmt::format("log {}: no LCM events (not an LCM log file?)", path));
  reader.finish();
  if (!options.replan) return report;

  std::map<std::string, std::shared_ptr<const sim::Scene>> scenes;
  std::map<std::string, std::string> scene_errors;
  for (const RecordedRequest& rec : report.requests) {
    ReplanOutcome o;
    const std::string& id = rec.request.scene_id;
    if (!rec.result || !rec.result->success) {
      o = replanRequest(rec, nullptr, options.replan_time_factor);  // only says why not
    } else if (!reader.sceneMjcf().count(id)) {
      o = notReplanned(rec, fmt::format("scene {} not in the log", id));
    } else {
      if (!scenes.count(id) && !scene_errors.count(id)) {
        const auto name = std::find_if(report.scenes.begin(), report.scenes.end(),
                                       [&](const ReplayReport::Scene& s) { return s.scene_id == id; });
        try {
          scenes[id] = sim::Scene::loadString(reader.sceneMjcf().at(id), name->name.empty() ? id : name->name);
        } catch (const InputError& e) {
          scene_errors[id] = e.what();
        }
      }
      o = scenes.count(id) ? replanRequest(rec, scenes[id], options.replan_time_factor)
                           : notReplanned(rec, fmt::format("scene {}: {}", id, scene_errors[id]));
    }
    report.replans.push_back(o);
    if (options.on_replan) options.on_replan(o);
  }
  return report;
}

}  // namespace grtc::replay
