#include "grtc/replay/session_video.h"

#include <fmt/format.h>

#include <algorithm>
#include <filesystem>
#include <map>
#include <optional>

#include "grtc/common/errors.h"
#include "grtc/messaging/bus.h"
#include "grtc/messaging/channels.h"
#include "grtc/messaging/log_bus.h"
#include "grtc/messaging/validate.h"
#include "grtc/sim/scene.h"
#include "grtc_msgs/action_outcome_t.hpp"
#include "grtc_msgs/exec_request_t.hpp"
#include "grtc_msgs/exec_status_t.hpp"
#include "grtc_msgs/plan_request_t.hpp"
#include "grtc_msgs/scene_t.hpp"
#include "grtc_msgs/session_status_t.hpp"
#include "grtc_msgs/world_state_t.hpp"

namespace grtc::replay {
namespace {

namespace ch = msg::channel;
using grtc_msgs::exec_status_t;
using grtc_msgs::plan_request_t;

struct LoggedState {
  double t = 0;
  int64_t id = 0;
  sim::Snapshot snapshot;
};

struct LoggedExec {
  double t = 0, t_end = -1;
  std::string session_id, exec_id, label;
  int64_t start_id = 0, result_id = 0;
  Plan plan;
  bool refused = false;
  std::string end;  ///< "done", "failed: <reason>", "refused: <reason>"
};

struct LoggedStatus {
  double t = 0;
  std::string session_id, state, action, failure_reason;
  int action_index = 0;
};

struct LoggedOutcome {
  double t = 0;
  std::string text;
};

// What a video needs from a log, each message checked as the live bus checks
// it (msg::Bus over the LogBus: decoding, validation, de-duplication).
struct Collected {
  std::string scene_id, scene_name, mjcf;
  std::vector<LoggedState> states;
  std::vector<LoggedExec> execs;
  std::vector<LoggedStatus> statuses;  ///< changes of state or action only
  std::vector<LoggedOutcome> outcomes;
  std::map<std::pair<std::string, int>, sim::TargetDisc> targets;  ///< (session, action index)
  double last_t = 0;
  long long events = 0;
};

Collected collect(const std::string& path) {
  Collected c;
  auto log = std::make_shared<msg::LogBus>(path);
  msg::Bus bus(log, "grtc-replay-video");
  int64_t first_utime = 0;
  double now = 0;
  std::vector<msg::Subscription> subs;
  // Subscribed first, so the LogBus calls it first for every event: the
  // typed handlers below read the event's time from `now`.
  subs.push_back(log->subscribe(".*", [&](const msg::RawMessage& e) {
    if (c.events++ == 0) first_utime = e.recv_utime;
    now = static_cast<double>(e.recv_utime - first_utime) * 1e-6;
    c.last_t = std::max(c.last_t, now);
  }));
  subs.push_back(bus.subscribe<grtc_msgs::scene_t>(ch::kScene, [&](const grtc_msgs::scene_t& m) {
    if (c.mjcf.empty()) c.scene_id = m.scene_id, c.scene_name = m.name, c.mjcf = m.mjcf;
  }));
  subs.push_back(bus.subscribe<grtc_msgs::world_state_t>(ch::kWorldState, [&](const grtc_msgs::world_state_t& m) {
    if (m.scene_id != c.scene_id) return;
    // Re-published states change nothing; a late copy of an older one neither.
    if (!c.states.empty() && m.state_id <= c.states.back().id) return;
    c.states.push_back({now, m.state_id, m.snapshot});
  }));
  subs.push_back(bus.subscribe<grtc_msgs::exec_request_t>(ch::kExecRequest, [&](const grtc_msgs::exec_request_t& m) {
    for (const LoggedExec& e : c.execs)
      if (e.session_id == m.session_id && e.exec_id == m.exec_id) return;  // re-sent
    LoggedExec e;
    e.t = now, e.session_id = m.session_id, e.exec_id = m.exec_id, e.label = m.label, e.start_id = m.start_state_id;
    for (int i = 0; i < m.num_controls; ++i) {
      e.plan.controls.push_back({m.controls[i][0], m.controls[i][1], m.controls[i][2]});
      e.plan.durations_s.push_back(m.durations_s[i]);
    }
    c.execs.push_back(std::move(e));
  }));
  subs.push_back(bus.subscribe<exec_status_t>(ch::kExecStatus, [&](const exec_status_t& m) {
    if (m.state == exec_status_t::STATE_RUNNING) return;
    for (LoggedExec& e : c.execs)
      if (e.exec_id == m.exec_id && e.t_end < 0) {
        e.t_end = now;
        e.result_id = m.result_state_id;
        e.refused = m.state == exec_status_t::STATE_REFUSED;
        e.end = m.state == exec_status_t::STATE_DONE ? "done"
                : fmt::format("{}: {}", e.refused ? "refused" : "failed", msg::printable(m.reason));
      }
  }));
  subs.push_back(bus.subscribe<grtc_msgs::session_status_t>(ch::kSessionStatus, [&](const grtc_msgs::session_status_t& m) {
    for (auto it = c.statuses.rbegin(); it != c.statuses.rend(); ++it)
      if (it->session_id == m.session_id) {
        if (it->state == m.state && it->action_index == m.action_index && it->action == m.action) return;
        break;
      }
    c.statuses.push_back({now, m.session_id, m.state, msg::printable(m.action), msg::printable(m.failure_reason),
                          m.action_index});
  }));
  subs.push_back(bus.subscribe<plan_request_t>(ch::kPlanRequest, [&](const plan_request_t& m) {
    if (m.kind == plan_request_t::KIND_REACH) return;
    c.targets.try_emplace({m.session_id, m.action_index},
                          sim::TargetDisc{m.target_x, m.target_y, m.target_radius > 0 ? m.target_radius : 0.1});
  }));
  subs.push_back(bus.subscribe<grtc_msgs::action_outcome_t>(ch::kActionOutcome, [&](const grtc_msgs::action_outcome_t& m) {
    c.outcomes.push_back({now, m.success ? fmt::format("action {} done", m.action_index)
                                         : fmt::format("action {} failed in {}: {}", m.action_index,
                                                       msg::printable(m.failed_phase), msg::printable(m.reason))});
  }));
  while (log->handle(0) > 0) {
  }
  return c;
}

std::string phaseWords(const std::string& state) {
  if (state == "waiting") return "waiting for the system";
  if (state == "guidance") return "waiting for guidance";
  if (state == "approach") return "planning the approach";
  if (state == "push") return "planning the push";
  if (state == "reach") return "planning the reach";
  if (state == "executing") return "executing";
  if (state == "succeeded" || state == "failed") return "session " + state;
  return state.empty() ? "before the session" : state;
}

// A mark at every change of the session's status and at every outcome.
std::vector<sim::TimelineMark> marks(const Collected& c, const std::string& session) {
  std::vector<const LoggedStatus*> statuses;
  for (const LoggedStatus& s : c.statuses)
    if (s.session_id == session) statuses.push_back(&s);
  std::vector<double> times;
  for (const LoggedStatus* s : statuses) times.push_back(s->t);
  for (const LoggedOutcome& o : c.outcomes) times.push_back(o.t);
  std::sort(times.begin(), times.end());
  times.erase(std::unique(times.begin(), times.end()), times.end());
  std::vector<sim::TimelineMark> out;
  for (double t : times) {
    const LoggedStatus* s = nullptr;
    for (const LoggedStatus* x : statuses)
      if (x->t <= t) s = x;
    std::string last;
    for (const LoggedOutcome& o : c.outcomes)
      if (o.t <= t) last = o.text;
    sim::TimelineMark m;
    m.t_s = t;
    m.phase = phaseWords(s ? s->state : "");
    if (s && !s->action.empty()) m.detail = fmt::format("action {}: {}", s->action_index, s->action);
    if (!last.empty()) m.detail += (m.detail.empty() ? "" : "  |  ") + ("last: " + last);
    m.action = s ? s->action_index : -1;
    if (auto it = c.targets.find({session, m.action}); it != c.targets.end() && s && s->state != "reach")
      m.target = it->second;
    out.push_back(std::move(m));
  }
  return out;
}

}  // namespace

SessionVideo sessionVideo(const std::string& path, const SessionVideoOptions& options) {
  std::error_code ec;
  if (!std::filesystem::exists(path, ec)) throw InputError(fmt::format("log {}: no such file", path));
  if (!std::filesystem::is_regular_file(path, ec)) throw InputError(fmt::format("log {}: not a regular file", path));
  const Collected c = collect(path);
  if (c.events == 0) throw InputError(fmt::format("log {}: no LCM events (not an LCM log file?)", path));
  if (c.mjcf.empty()) throw InputError(fmt::format("log {}: no scene (GRTC_SCENE) to draw", path));
  if (c.states.empty()) throw InputError(fmt::format("log {}: no world state (GRTC_WORLD_STATE) of its scene", path));

  SessionVideo v;
  v.scene = sim::Scene::loadString(c.mjcf, c.scene_name.empty() ? c.scene_id : c.scene_name);
  v.session_s = c.last_t;
  const std::string session = c.statuses.empty() ? "" : c.statuses.back().session_id;
  for (const LoggedState& s : c.states)
    if (s.snapshot.size() != static_cast<size_t>(v.scene->snapshotSize()))
      throw InputError(fmt::format("log {}: world state {} has {} snapshot values, scene {} needs {}", path, s.id,
                                   s.snapshot.size(), v.scene->label(), v.scene->snapshotSize()));

  const auto stateById = [&c](int64_t id) -> const LoggedState* {
    for (const LoggedState& st : c.states)
      if (st.id == id) return &st;
    return nullptr;
  };
  sim::Timeline tl;
  tl.first = c.states.front().snapshot;
  tl.start_label = fmt::format("start: scene {}{}", v.scene->label(), session.empty() ? "" : ", session " + session);
  tl.marks = marks(c, session);
  for (const LoggedExec& e : c.execs) {
    if (!session.empty() && e.session_id != session) continue;
    const LoggedState* start = stateById(e.start_id);
    if (e.refused || !start) {
      ++v.skipped_executions;
      continue;
    }
    sim::TimelineExecution x;
    x.t0_s = e.t;
    x.t1_s = e.t_end >= e.t ? e.t_end : e.t + e.plan.totalDuration();
    x.start = start->snapshot;
    x.plan = e.plan;
    x.label = fmt::format("executing {}{}", e.label.empty() ? e.exec_id : e.label,
                          e.end.empty() || e.end == "done" ? "" : " (" + e.end + ")");
    // Then the state the executor reported; else the newest logged soon after.
    const LoggedState* after = stateById(e.result_id);
    if (!after)
      for (const LoggedState& st : c.states)
        if (st.t <= x.t1_s + 1.0 && st.id > start->id) after = &st;
    if (after) x.after = after->snapshot;
    tl.executions.push_back(std::move(x));
    ++v.executions;
    v.motion_s += e.plan.totalDuration();
  }
  tl.end_s = c.last_t;
  tl.last = c.states.back().snapshot;
  const LoggedStatus* last = nullptr;
  for (const LoggedStatus& s : c.statuses)
    if (s.session_id == session) last = &s;
  tl.end_label = last ? phaseWords(last->state) : "end of the log";
  if (last && !last->failure_reason.empty()) tl.end_label += " (" + last->failure_reason + ")";
  v.segments = sim::layoutTimeline(tl, options.max_pause_s, options.hold_s);
  return v;
}

}  // namespace grtc::replay
