#include "grtc/bridge/bridge.h"

#include <fmt/format.h>
#include <spdlog/spdlog.h>

#include <algorithm>
#include <cmath>

#include "grtc/common/errors.h"
#include "grtc/messaging/channels.h"
#include "grtc/messaging/convert.h"

// The bridge facing the bus: configuration, the loop's step, what it learns
// from the bus, and the admission of plans. Executing and reporting them:
// bridge_run.cc.

namespace grtc::bridge {

namespace ch = msg::channel;
using grtc_msgs::exec_request_t;
using grtc_msgs::exec_status_t;
using msg::execName;

namespace {

msg::ExecEndpoint::Config endpointConfig(const BridgeConfig& c) {
  msg::ExecEndpoint::Config e;
  e.remembered_execs = c.remembered_execs;
  e.refusal_level = spdlog::level::warn;  // someone sent the robot a plan it must not run
  return e;
}

}  // namespace

void validate(const BridgeConfig& c) {
  validate(c.limits);
  requirePositive(c.tick_s, "--tick");
  if (!std::isfinite(c.deviation_limit_m) || c.deviation_limit_m < 0)
    throw InputError(fmt::format("--deviation-limit: must be a non-negative number of metres, got {}", c.deviation_limit_m));
  requirePositive(c.watchdog_s, "--watchdog");
  requirePositive(c.session_timeout_s, "session_timeout_s");
  if (!std::isfinite(c.settle_s) || c.settle_s < 0) throw InputError(fmt::format("--settle: must not be negative, got {}", c.settle_s));
  if (!std::isfinite(c.pace) || c.pace < 0) throw InputError(fmt::format("--pace: must not be negative, got {}", c.pace));
  requirePositive(c.status_rate_hz, "status_rate_hz");
  requirePositive(c.adopt_timeout_s, "adopt_timeout_s");
  requirePositive(c.resend_s, "resend_s");
  requirePositive(c.slice_s, "slice_s");
  if (c.remembered_execs < 1) throw InputError("remembered_execs: must be at least 1");
}

Bridge::Bridge(msg::Bus& bus, std::unique_ptr<RobotBackend> backend, BridgeConfig config)
    : Bridge(bus, std::move(backend), std::move(config), bus.clock()) {}

Bridge::Bridge(msg::Bus& bus, std::unique_ptr<RobotBackend> backend, BridgeConfig config, const Clock& clock)
    : bus_(bus), clock_(clock), backend_(std::move(backend)), config_(std::move(config)), limiter_(config_.limits),
      endpoint_(bus, *this, endpointConfig(config_), clock) {
  validate(config_);
  subs_.push_back(bus_.subscribe<grtc_msgs::scene_t>(ch::kScene, [this](const auto& m) { onScene(m); }));
  subs_.push_back(bus_.subscribe<grtc_msgs::world_state_t>(ch::kWorldState, [this](const auto& m) { onWorldState(m); }));
  subs_.push_back(
      bus_.subscribe<grtc_msgs::session_status_t>(ch::kSessionStatus, [this](const auto& m) { onSessionStatus(m); }));
  subs_.push_back(bus_.subscribe<grtc_msgs::estop_t>(ch::kEstop, [this](const auto& m) { onEstop(m); }));
  endpoint_.listen();
}

Bridge::~Bridge() {
  // Whatever happens to this process, the robot is left braking.
  if (backend_ && backend_->begun()) backend_->halt();
}

Bridge::Stats Bridge::stats() const {
  Stats s = stats_;
  s.refused = endpoint_.stats().refused;
  return s;
}

void Bridge::requestStop() {
  msg::Node::requestStop();
  if (backend_->begun()) backend_->halt();
}

void Bridge::poll(int timeout_ms) {
  const Clock::duration wait = std::clamp<Clock::duration>(step(), Clock::duration::zero(),
                                                           std::chrono::milliseconds(std::max(timeout_ms, 0)));
  bus_.dispatch(wait);  // a transport error is logged by the bus; the caller's loop decides
  step();
}

Clock::duration Bridge::step() {
  Clock::time_point next = clock_.now() + std::chrono::hours(1);
  if (!backend_->begun() || (!ready_ && !report_)) beginIfReady();
  if (report_) {
    serviceReport();
    if (report_) next = std::min(next, after(report_->last_sent, config_.resend_s));
  }
  if (active_) runDueTicks(next);
  const Clock::time_point now = clock_.now();
  if (now >= next_bridge_status_) publishBridgeStatus();
  next = std::min(next, next_bridge_status_);
  if (!ready_) next = std::min(next, now + std::chrono::milliseconds(100));
  return std::max(next - clock_.now(), Clock::duration::zero());
}

// ---- what the bridge learns from the bus ----

void Bridge::onScene(const grtc_msgs::scene_t& m) {
  if (m.scene_id == scene_id_) return;
  if (active_ || report_) {
    spdlog::warn("scene {} ({}): ignored while executing in scene {}", m.scene_id, m.name, scene_id_);
    return;
  }
  try {
    scene_ = sim::Scene::loadString(m.mjcf, m.name);
  } catch (const InputError& e) {
    spdlog::error("scene {}: rejected: {}", m.scene_id, e.what());
    return;
  }
  if (!scene_id_.empty()) spdlog::warn("scene changed from {} to {} ({}): the robot starts over", scene_id_, m.scene_id, m.name);
  mjcf_ = m.mjcf, scene_label_ = m.name, scene_id_ = m.scene_id;
  expected_ = std::make_unique<sim::World>(scene_);
  world_.reset();
  ready_ = false;
}

void Bridge::onWorldState(const grtc_msgs::world_state_t& m) {
  if (m.scene_id != scene_id_) return;
  world_ = m;
  if (report_ && m.source == "observed" && m.state_id == report_->observation.based_on_state_id + 1) {
    ++stats_.observations;
    if (const msg::ExecEndpoint::InFlight* e = endpoint_.inFlight(); e && e->held) {
      exec_status_t s = *e->held;
      s.result_state_id = m.state_id;
      endpoint_.finish(s);
      spdlog::info("exec {}: {}{} after {}/{} controls; observed state adopted as state {}", execName(s.session_id, s.exec_id),
                   s.state == exec_status_t::STATE_DONE ? "done" : "stopped: ", s.reason, s.controls_done,
                   s.controls_total, m.state_id);
    } else {
      spdlog::info("start observed: adopted as state {}; ready for plans", m.state_id);
    }
    report_.reset();
    ready_ = true;
  }
}

void Bridge::onSessionStatus(const grtc_msgs::session_status_t& m) {
  if (!config_.session_id.empty() && m.session_id != config_.session_id) return;
  const Clock::time_point now = clock_.now();
  const bool final = msg::isFinalSessionState(m.state);
  if (m.session_id == session_.id) {
    if (m.header.sender_id != session_.coordinator) return;  // someone else claiming the session
    session_.last_heard = now;
    session_.final = final;
    return;
  }
  // A new session takes over only from one that ended or fell silent.
  if (final || sessionCurrent(now)) return;
  if (active_ || report_) return;
  session_ = {m.session_id, m.header.sender_id, now, false};
  spdlog::info("session {} of {}: plans are taken from it", m.session_id, m.header.sender_id);
}

bool Bridge::sessionCurrent(const Clock::time_point& now) const {
  return !session_.id.empty() && !session_.final && secondsBetween(session_.last_heard, now) <= config_.session_timeout_s;
}

void Bridge::onEstop(const grtc_msgs::estop_t& m) {
  // Every ENGAGE halts (it is never filtered), but the status goes out only
  // when something changed: a flood of ENGAGEs (a stuck button, a hostile
  // sender: ENGAGE needs no key) must not become a flood of statuses. The
  // periodic status still says "latched" at its own rate.
  bool changed = false;
  if (m.command == grtc_msgs::estop_t::COMMAND_ENGAGE) {
    if (backend_->begun()) backend_->halt();
    limiter_.reset();
    if (!estop_latched_) spdlog::warn("E-STOP engaged by {}: {}", m.header.sender_id, m.reason.empty() ? "(no reason)" : m.reason);
    changed = !estop_latched_;
    estop_latched_ = true;
    if (active_ && active_->phase == Phase::kRunning) {
      stop("estop");
      changed = true;
    }
  } else if (estop_latched_) {
    estop_latched_ = false;
    changed = true;
    spdlog::warn("e-stop reset by {}: {}", m.header.sender_id, m.reason.empty() ? "(no reason)" : m.reason);
  }
  if (changed) publishBridgeStatus();
}

// ---- accepting a plan (the endpoint's runner) ----

std::string Bridge::checkExpected(const sim::Snapshot& start, const planner::Plan& plan, std::string& detail) {
  expected_->restore(start);
  for (size_t i = 0; i < plan.controls.size(); ++i) {
    const sim::RolloutResult r = expected_->applyTwist(plan.controls[i], plan.durations_s[i]);
    if (!r.valid()) {
      detail = fmt::format("control {}: {} in the planner's model", i, sim::violationName(r.violation));
      return "invalid_plan";
    }
    const Pose2 p = expected_->robotPose();
    if (!workspace_.contains(p.x, p.y)) {
      detail = fmt::format("control {} ends at base ({:.3f}, {:.3f}), workspace x {:.2f}..{:.2f}, y {:.2f}..{:.2f}", i, p.x,
                           p.y, workspace_.x_min, workspace_.x_max, workspace_.y_min, workspace_.y_max);
      return "workspace";
    }
  }
  return "";
}

std::optional<msg::ExecRefusal> Bridge::admit(const exec_request_t& req) {
  using R = msg::ExecRefusal;
  if (estop_latched_) return R{"estop_latched", "the e-stop is engaged; reset it first"};
  if (!ready_) return R{"not_ready", "the start state has not been observed yet"};
  if (active_ || report_) return R{"busy", "an execution is running"};
  if (!config_.session_id.empty() && req.session_id != config_.session_id)
    return R{"other_session", fmt::format("this bridge serves session {}", config_.session_id)};
  if (!sessionCurrent(clock_.now())) return R{"no_session", "no running session heard on " + std::string(ch::kSessionStatus)};
  if (req.session_id != session_.id) return R{"other_session", fmt::format("the current session is {}", session_.id)};
  if (req.header.sender_id != session_.coordinator)
    return R{"other_sender", fmt::format("session {} is coordinated by {}", session_.id, session_.coordinator)};
  const double age_s = static_cast<double>(clock_.wallUtime() - req.header.utime) * 1e-6;
  if (age_s > config_.limits.max_request_age_s)
    return R{"stale_plan", fmt::format("sent {:.1f} s ago, at most {:.1f}", age_s, config_.limits.max_request_age_s)};
  if (!world_) return R{"no_world_state", "no world state yet"};
  if (req.start_state_id != world_->state_id)
    return R{"stale_start", fmt::format("start_state_id {}, current state {}", req.start_state_id, world_->state_id)};
  if (req.controls.size() != static_cast<size_t>(req.num_controls) ||
      req.durations_s.size() != static_cast<size_t>(req.num_controls))
    return R{"malformed_plan", "array lengths differ from num_controls"};
  Admitted a;
  a.plan = msg::takePlan(req);
  if (const Refusal r = checkPlanLimits(a.plan, config_.limits); r.refused()) return R{r.reason, r.detail};
  try {
    a.start = msg::snapshotOf(*world_, *scene_);
  } catch (const InputError& e) {
    return R{"no_world_state", e.what()};
  }
  std::string detail;
  if (const std::string why = checkExpected(a.start, a.plan, detail); !why.empty()) return R{why, detail};
  admitted_ = std::move(a);
  return std::nullopt;
}

void Bridge::begin(const exec_request_t& req) {
  Execution e;
  e.plan = std::move(admitted_->plan);
  e.paced_from = clock_.now();
  expected_->restore(admitted_->start);  // stepped beside the robot, tick by tick
  admitted_.reset();
  limiter_.reset();  // the robot is at rest after the last observation
  spdlog::info("exec {} '{}': accepted, {} controls, {:.1f} s of motion, from state {}", execName(req.session_id, req.exec_id),
               req.label, req.num_controls, e.plan.totalDuration(), endpoint_.inFlight()->start_state_id);
  active_ = std::move(e);
}

}  // namespace grtc::bridge
