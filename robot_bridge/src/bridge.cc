#include "grtc/bridge/bridge.h"

#include <fmt/format.h>
#include <spdlog/spdlog.h>

#include <algorithm>
#include <cmath>
#include <thread>

#include "grtc/common/errors.h"
#include "grtc/messaging/channels.h"
#include "grtc/messaging/convert.h"

namespace grtc::bridge {

namespace ch = msg::channel;
using grtc_msgs::exec_request_t;
using grtc_msgs::exec_status_t;

namespace {

std::chrono::steady_clock::duration seconds(double s) {
  return std::chrono::duration_cast<std::chrono::steady_clock::duration>(std::chrono::duration<double>(s));
}

double secondsBetween(std::chrono::steady_clock::time_point a, std::chrono::steady_clock::time_point b) {
  return std::chrono::duration<double>(b - a).count();
}

// Exec ids carry their session already ("<session>/e<n>"); a foreign one may not.
std::string execName(const std::string& session_id, const std::string& exec_id) {
  return exec_id.rfind(session_id, 0) == 0 ? exec_id : session_id + "/" + exec_id;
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
    : bus_(bus), backend_(std::move(backend)), config_(std::move(config)), limiter_(config_.limits),
      recent_(config_.remembered_execs) {
  validate(config_);
  subs_.push_back(bus_.subscribe<grtc_msgs::scene_t>(ch::kScene, [this](const auto& m) { onScene(m); }));
  subs_.push_back(bus_.subscribe<grtc_msgs::world_state_t>(ch::kWorldState, [this](const auto& m) { onWorldState(m); }));
  subs_.push_back(
      bus_.subscribe<grtc_msgs::session_status_t>(ch::kSessionStatus, [this](const auto& m) { onSessionStatus(m); }));
  subs_.push_back(bus_.subscribe<grtc_msgs::estop_t>(ch::kEstop, [this](const auto& m) { onEstop(m); }));
  subs_.push_back(bus_.subscribe<exec_request_t>(ch::kExecRequest, [this](const auto& m) { onExecRequest(m); }));
}

Bridge::~Bridge() {
  // Whatever happens to this process, the robot is left braking.
  if (backend_ && backend_->begun()) backend_->halt();
}

void Bridge::run(const std::atomic<bool>& stop) {
  while (!stop.load()) poll(100);
  if (backend_->begun()) backend_->halt();
}

void Bridge::poll(int timeout_ms) {
  const Clock::duration wait = std::clamp<Clock::duration>(duties(), Clock::duration::zero(),
                                                           std::chrono::milliseconds(std::max(timeout_ms, 0)));
  if (!bus_.dispatch(wait)) std::this_thread::sleep_for(std::chrono::milliseconds(10));
  duties();
}

Bridge::Clock::duration Bridge::duties() {
  Clock::time_point now = Clock::now();
  Clock::time_point next = now + std::chrono::hours(1);
  if (!backend_->begun() || (!ready_ && !report_)) beginIfReady();
  if (report_) {
    serviceReport();
    if (report_) next = std::min(next, report_->last_sent + seconds(config_.resend_s));
  }
  if (active_) {
    const double pace = backend_->realTime() ? 1.0 : config_.pace;
    if (pace > 0) {
      // Paced: each tick when the clock reaches its time.
      while (active_) {
        Execution& e = *active_;
        const Clock::time_point due = e.started + seconds(e.motion_s / pace);
        const Clock::time_point now_tick = Clock::now();
        if (now_tick < due) {
          next = std::min(next, due);
          break;
        }
        // Far behind (the process was stalled): the time is lost, not
        // caught up in a burst of commands; the schedule starts again now.
        if (now_tick - due > seconds(3 * config_.tick_s / pace)) {
          spdlog::warn("exec {}: {:.2f} s behind the plan's clock (stalled?): continuing from now",
                       execName(e.status.session_id, e.status.exec_id), std::chrono::duration<double>(now_tick - due).count());
          e.started = now_tick - seconds(e.motion_s / pace);
        }
        tick();
      }
    } else {
      const Clock::time_point slice_end = Clock::now() + seconds(config_.slice_s);
      while (active_ && Clock::now() < slice_end) tick();
      if (active_) next = Clock::now();
    }
  }
  now = Clock::now();
  if (now >= next_bridge_status_) publishBridgeStatus();
  next = std::min(next, next_bridge_status_);
  if (!ready_) next = std::min(next, now + std::chrono::milliseconds(100));
  return std::max(next - Clock::now(), Clock::duration::zero());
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
    if (report_->final_status) {
      exec_status_t s = *report_->final_status;
      s.result_state_id = m.state_id;
      recent_.remember(s);
      publishStatus(s);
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
  const Clock::time_point now = Clock::now();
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
  if (m.command == grtc_msgs::estop_t::COMMAND_ENGAGE) {
    if (backend_->begun()) backend_->halt();
    limiter_.reset();
    if (!estop_latched_) spdlog::warn("E-STOP engaged by {}: {}", m.header.sender_id, m.reason.empty() ? "(no reason)" : m.reason);
    estop_latched_ = true;
    if (active_ && active_->phase == Phase::kRunning) stop("estop");
  } else if (estop_latched_) {
    estop_latched_ = false;
    spdlog::warn("e-stop reset by {}: {}", m.header.sender_id, m.reason.empty() ? "(no reason)" : m.reason);
  }
  publishBridgeStatus();
}

// ---- accepting a plan ----

void Bridge::refuse(const exec_request_t& req, const std::string& reason, const std::string& detail) {
  publishStatus(msg::refusalOf(req, reason, world_ ? world_->state_id : 0));
  ++stats_.refused;
  last_refusal_ = fmt::format("{}: {}", req.exec_id, reason);
  spdlog::warn("exec {} '{}' from {}: refused: {} ({})", execName(req.session_id, req.exec_id), req.label,
               req.header.sender_id, reason, detail);
}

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

void Bridge::onExecRequest(const exec_request_t& req) {
  if (active_ && active_->status.session_id == req.session_id && active_->status.exec_id == req.exec_id) {
    publishStatus(active_->status);  // a repeat: it is running
    return;
  }
  if (const exec_status_t* done = recent_.recall(req.session_id, req.exec_id)) return publishStatus(*done);
  if (report_ && report_->final_status && report_->final_status->exec_id == req.exec_id) return;  // reporting it

  const Clock::time_point now = Clock::now();
  if (estop_latched_) return refuse(req, "estop_latched", "the e-stop is engaged; reset it first");
  if (!ready_) return refuse(req, "not_ready", "the start state has not been observed yet");
  if (active_ || report_) return refuse(req, "busy", "an execution is running");
  if (!config_.session_id.empty() && req.session_id != config_.session_id)
    return refuse(req, "other_session", fmt::format("this bridge serves session {}", config_.session_id));
  if (!sessionCurrent(now)) return refuse(req, "no_session", "no running session heard on " + std::string(ch::kSessionStatus));
  if (req.session_id != session_.id)
    return refuse(req, "other_session", fmt::format("the current session is {}", session_.id));
  if (req.header.sender_id != session_.coordinator)
    return refuse(req, "other_sender", fmt::format("session {} is coordinated by {}", session_.id, session_.coordinator));
  const double age_s = static_cast<double>(msg::nowUtime() - req.header.utime) * 1e-6;
  if (age_s > config_.limits.max_request_age_s)
    return refuse(req, "stale_plan", fmt::format("sent {:.1f} s ago, at most {:.1f}", age_s, config_.limits.max_request_age_s));
  if (!world_) return refuse(req, "no_world_state", "no world state yet");
  if (req.start_state_id != world_->state_id)
    return refuse(req, "stale_start", fmt::format("start_state_id {}, current state {}", req.start_state_id, world_->state_id));
  if (req.controls.size() != static_cast<size_t>(req.num_controls) ||
      req.durations_s.size() != static_cast<size_t>(req.num_controls))
    return refuse(req, "malformed_plan", "array lengths differ from num_controls");
  planner::Plan plan = msg::takePlan(req);
  if (const Refusal r = checkPlanLimits(plan, config_.limits); r.refused()) return refuse(req, r.reason, r.detail);
  sim::Snapshot start;
  try {
    start = msg::snapshotOf(*world_, *scene_);
  } catch (const InputError& e) {
    return refuse(req, "no_world_state", e.what());
  }
  std::string detail;
  if (const std::string why = checkExpected(start, plan, detail); !why.empty()) return refuse(req, why, detail);

  Execution e;
  e.plan = std::move(plan);
  e.label = req.label;
  e.start_state_id = world_->state_id;
  e.status.session_id = req.session_id;
  e.status.exec_id = req.exec_id;
  e.status.state = exec_status_t::STATE_RUNNING;
  e.status.controls_done = 0;
  e.status.controls_total = req.num_controls;
  e.status.result_state_id = world_->state_id;
  e.started = e.last_status = now;
  expected_->restore(start);  // stepped beside the robot, tick by tick
  limiter_.reset();           // the robot is at rest after the last observation
  spdlog::info("exec {} '{}': accepted, {} controls, {:.1f} s of motion, from state {}", execName(req.session_id, req.exec_id),
               req.label, req.num_controls, e.plan.totalDuration(), e.start_state_id);
  publishStatus(e.status);
  active_ = std::move(e);
}

// ---- executing ----

void Bridge::tick() {
  Execution& e = *active_;
  if (e.phase == Phase::kRunning) runTick(e);
  else if (e.phase == Phase::kSettling) settleTick(e);
}

void Bridge::runTick(Execution& e) {
  const Clock::time_point now = Clock::now();
  if (secondsBetween(session_.last_heard, now) > config_.watchdog_s) return stop("watchdog");
  if (e.control >= e.plan.controls.size()) return stop("");
  const sim::Twist& target = e.plan.controls[e.control];
  const double duration = e.plan.durations_s[e.control];
  const double chunk = std::min(config_.tick_s, duration - e.in_control_s);
  backend_->command(limiter_.next(target, chunk));
  const std::string violation = backend_->advance(chunk);
  expected_->applyTwist(target, chunk);
  e.in_control_s += chunk;
  e.motion_s += chunk;
  if (e.in_control_s >= duration - 1e-9) {
    ++e.control;
    e.in_control_s = 0;
    e.status.controls_done = static_cast<int32_t>(e.control);
  }
  if (!violation.empty()) return stop(violation);

  const std::optional<Observation> seen = backend_->observe();
  if (!seen) return stop("observation_lost");
  if (!workspace_.contains(seen->robot[0], seen->robot[1])) return stop("workspace");
  // Deviation: the largest planar position error, base or any object.
  const Pose2 base = expected_->robotPose();
  double deviation = std::hypot(seen->robot[0] - base.x, seen->robot[1] - base.y);
  std::string worst = "robot";
  for (size_t i = 0; i < seen->objects.size() && i < scene_->objects().size(); ++i) {
    const Pose2 p = expected_->objectPose(static_cast<int>(i));
    const double d = std::hypot(seen->objects[i].x - p.x, seen->objects[i].y - p.y);
    if (d > deviation) deviation = d, worst = scene_->objects()[i].name;
  }
  if (deviation > e.max_deviation_m) e.max_deviation_m = deviation, e.max_deviation_body = worst;
  e.last_seen = seen;
  stats_.max_deviation_m = std::max(stats_.max_deviation_m, deviation);
  if (config_.deviation_limit_m > 0 && deviation > config_.deviation_limit_m) {
    spdlog::warn("exec {}: observed state {:.3f} m from the plan's expected state (limit {:.3f}) at {:.2f} s",
                 execName(e.status.session_id, e.status.exec_id), deviation, config_.deviation_limit_m, e.motion_s);
    return stop("deviation");
  }
  // A simulated robot has already run the last chunk; a real one runs it
  // until the next tick, which then stops it (stopping now would cut it).
  if (e.control >= e.plan.controls.size() && !backend_->realTime()) return stop("");

  if ((e.status.controls_done != e.published_done && secondsBetween(e.last_status, now) >= 0.1) ||
      secondsBetween(e.last_status, now) >= 1.0) {
    e.last_status = now;
    e.published_done = e.status.controls_done;
    publishStatus(e.status);
  }
}

void Bridge::stop(const std::string& reason) {
  Execution& e = *active_;
  backend_->halt();
  limiter_.reset();
  e.end_reason = reason;
  e.phase = Phase::kSettling;
  e.settle_left_s = config_.settle_s;
  if (!reason.empty())
    spdlog::warn("exec {} '{}': stopped: {} after {}/{} controls", execName(e.status.session_id, e.status.exec_id), e.label,
                 reason, e.status.controls_done, e.status.controls_total);
  if (e.settle_left_s <= 0) settleTick(e);
}

// Where the goal sits in the gripper, as planned and as last seen: what
// tells a missed grasp's cause (too shallow, off to a side) at a glance.
std::string Bridge::goalInGripper(const Execution& e) const {
  if (!e.last_seen || e.last_seen->objects.size() != scene_->objects().size()) return "";
  const int g = scene_->goalIndex();
  const sim::GraspStatus planned = expected_->graspStatus();
  const Observation& o = *e.last_seen;
  const sim::GraspStatus seen = sim::graspStatusOf(*scene_, {o.robot[0], o.robot[1], o.robot[2]},
                                                   o.objects[g].x, o.objects[g].y);
  return fmt::format("; goal in the gripper frame: planned depth {:.3f} lateral {:.3f} m{}, seen {:.3f} {:.3f} m{}",
                     planned.depth_m, planned.lateral_m, planned.reached() ? " (grasped)" : "", seen.depth_m,
                     seen.lateral_m, seen.reached() ? " (grasped)" : "");
}

void Bridge::settleTick(Execution& e) {
  // Held still while what was set moving comes to rest, so the observation
  // is of a world at rest (an observation carries no velocities).
  if (e.settle_left_s > 0) {
    const double chunk = std::min(config_.tick_s, e.settle_left_s);
    backend_->halt();
    const std::string violation = backend_->advance(chunk);
    e.settle_left_s -= chunk;
    e.motion_s += chunk;
    if (!violation.empty() && (e.end_reason.empty() || e.end_reason == "deviation")) {
      e.end_reason = violation;
      e.settle_left_s = 0;
    }
    if (e.settle_left_s > 1e-9) return;
  }
  exec_status_t s = e.status;
  s.state = e.end_reason.empty() ? exec_status_t::STATE_DONE : exec_status_t::STATE_FAILED;
  s.reason = e.end_reason;
  ++stats_.executed;
  if (!e.end_reason.empty()) ++stats_.stopped;
  spdlog::info("exec {} '{}': {} of motion, largest deviation {:.3f} m ({}){}", execName(s.session_id, s.exec_id),
               e.label, fmt::format("{:.2f} s", e.motion_s), e.max_deviation_m,
               e.max_deviation_body.empty() ? "-" : e.max_deviation_body, goalInGripper(e));
  const int64_t based_on = e.start_state_id;
  active_.reset();
  observeAndReport(s, based_on);
}

// ---- observing and reporting ----

void Bridge::beginIfReady() {
  if (!scene_ || !world_ || active_ || report_) return;
  if (!backend_->begun()) {
    try {
      backend_->begin(mjcf_, scene_label_, msg::snapshotOf(*world_, *scene_));
    } catch (const InputError& e) {
      spdlog::error("backend {}: cannot start: {}", backend_->name(), e.what());
      return;
    }
    if (config_.limits.workspace.empty()) {
      const sim::ShelfInterior& shelf = scene_->shelf();
      workspace_ = defaultWorkspace({shelf.x_min, shelf.x_max, shelf.y_min, shelf.y_max}, scene_->gripperInBase(),
                                    {world_->robot_pose[0], world_->robot_pose[1], world_->robot_pose[2]});
    } else {
      workspace_ = config_.limits.workspace;
    }
    spdlog::info("backend {} started in scene {}; workspace x {:.2f}..{:.2f} y {:.2f}..{:.2f}", backend_->name(),
                 scene_label_, workspace_.x_min, workspace_.x_max, workspace_.y_min, workspace_.y_max);
  }
  if (!ready_) observeAndReport(std::nullopt, world_->state_id);
}

void Bridge::observeAndReport(std::optional<exec_status_t> final_status, int64_t based_on) {
  const std::optional<Observation> seen = backend_->observe();
  if (!seen) {
    const std::string why = backend_->observationProblem();
    if (final_status) {
      final_status->state = exec_status_t::STATE_FAILED;
      final_status->reason = "observation_lost";
      final_status->result_state_id = world_ ? world_->state_id : 0;
      recent_.remember(*final_status);
      publishStatus(*final_status);
      spdlog::error("exec {}: no observation after it ({}): reported failed", final_status->exec_id, why);
    } else {
      static int complaints = 0;
      if (++complaints <= 3 || complaints % 100 == 0) spdlog::warn("start state: no observation yet ({})", why);
    }
    return;
  }
  grtc_msgs::observed_state_t m;
  m.session_id = final_status ? final_status->session_id : "";
  m.exec_id = final_status ? final_status->exec_id : "";
  m.scene_id = scene_id_;
  m.based_on_state_id = based_on;
  m.observation_id = ++observation_seq_;
  m.observed_utime = msg::nowUtime();
  for (int k = 0; k < 3; ++k) m.robot_pose[k] = seen->robot[k];
  m.num_objects = static_cast<int32_t>(seen->objects.size());
  for (const BodyPose& o : seen->objects) {
    m.object_names.push_back(o.name);
    m.object_poses.push_back({o.x, o.y, o.z, o.qw, o.qx, o.qy, o.qz});
  }
  Report r;
  r.observation = m;
  r.final_status = std::move(final_status);
  r.first_sent = r.last_sent = Clock::now();
  bus_.publish(ch::kObservedState, m);
  report_ = std::move(r);
}

void Bridge::serviceReport() {
  Report& r = *report_;
  const Clock::time_point now = Clock::now();
  if (secondsBetween(r.first_sent, now) > config_.adopt_timeout_s) {
    spdlog::error("observation {}: not adopted by the state server within {:.1f} s (is grtc-sim running with --executor bridge?)",
                  r.observation.observation_id, config_.adopt_timeout_s);
    if (r.final_status) {
      exec_status_t s = *r.final_status;
      s.state = exec_status_t::STATE_FAILED;
      s.reason = "observation_not_adopted";
      s.result_state_id = world_ ? world_->state_id : 0;
      recent_.remember(s);
      publishStatus(s);
    }
    report_.reset();
    return;
  }
  if (secondsBetween(r.last_sent, now) >= config_.resend_s) {
    r.last_sent = now;
    grtc_msgs::observed_state_t m = r.observation;
    bus_.publish(ch::kObservedState, m);
  }
}

void Bridge::publishStatus(exec_status_t status) { bus_.publish(ch::kExecStatus, status); }

void Bridge::publishBridgeStatus() {
  grtc_msgs::bridge_status_t m;
  m.backend = backend_->name();
  m.state = estop_latched_ ? grtc_msgs::bridge_status_t::STATE_ESTOP
            : active_      ? grtc_msgs::bridge_status_t::STATE_EXECUTING
                           : grtc_msgs::bridge_status_t::STATE_IDLE;
  m.session_id = session_.id;
  m.exec_id = active_ ? active_->status.exec_id : "";
  m.controls_done = active_ ? active_->status.controls_done : 0;
  m.controls_total = active_ ? active_->status.controls_total : 0;
  const sim::Twist& t = limiter_.current();
  m.twist[0] = t.vx, m.twist[1] = t.vy, m.twist[2] = t.wz;
  m.deviation_m = active_ ? active_->max_deviation_m : 0.0;
  m.executed = stats_.executed;
  m.refused = stats_.refused;
  m.last_refusal = last_refusal_;
  bus_.publish(ch::kBridgeStatus, m);
  next_bridge_status_ = Clock::now() + seconds(1.0 / config_.status_rate_hz);
}

}  // namespace grtc::bridge
