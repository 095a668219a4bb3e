#include <fmt/format.h>
#include <spdlog/spdlog.h>

#include <algorithm>
#include <cmath>

#include "grtc/bridge/bridge.h"
#include "grtc/common/errors.h"
#include "grtc/messaging/channels.h"
#include "grtc/messaging/convert.h"

// The bridge executing an admitted plan tick by tick on its backend, beside
// the planner's model (the expected state), and reporting the observed world
// after it (docs/bridge.md, "What happens to a plan").

namespace grtc::bridge {

namespace ch = msg::channel;
using grtc_msgs::exec_status_t;
using msg::execName;

std::string Bridge::runningName() const { return execName(running().session_id, running().exec_id); }

// ---- executing ----

void Bridge::runDueTicks(Clock::time_point& next) {
  const double pace = backend_->realTime() ? 1.0 : config_.pace;
  if (pace > 0) {
    // Paced: each tick when the clock reaches its time.
    while (active_) {
      Execution& e = *active_;
      const Clock::time_point due = after(e.paced_from, e.motion_s / pace);
      const Clock::time_point now = clock_.now();
      if (now < due) {
        next = std::min(next, due);
        return;
      }
      // Far behind (the process was stalled): the time is lost, not caught
      // up in a burst of commands; the schedule starts again now.
      if (secondsBetween(due, now) > 3 * config_.tick_s / pace) {
        spdlog::warn("exec {}: {:.2f} s behind the plan's clock (stalled?): continuing from now", runningName(),
                     secondsBetween(due, now));
        e.paced_from = after(now, -e.motion_s / pace);
      }
      tick();
    }
  } else {
    const Clock::time_point slice_end = after(clock_.now(), config_.slice_s);
    while (active_ && clock_.now() < slice_end) tick();
    if (active_) next = clock_.now();
  }
}

void Bridge::tick() {
  Execution& e = *active_;
  if (e.phase == Phase::kRunning) runTick(e);
  else if (e.phase == Phase::kSettling) settleTick(e);
}

void Bridge::runTick(Execution& e) {
  const Clock::time_point now = clock_.now();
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
    endpoint_.progress(static_cast<int32_t>(e.control));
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
                 runningName(), deviation, config_.deviation_limit_m, e.motion_s);
    return stop("deviation");
  }
  // A simulated robot has already run the last chunk; a real one runs it
  // until the next tick, which then stops it (stopping now would cut it).
  if (e.control >= e.plan.controls.size() && !backend_->realTime()) return stop("");

  endpoint_.reportProgress();
}

void Bridge::stop(const std::string& reason) {
  Execution& e = *active_;
  backend_->halt();
  limiter_.reset();
  e.end_reason = reason;
  e.phase = Phase::kSettling;
  e.settle_left_s = config_.settle_s;
  if (!reason.empty())
    spdlog::warn("exec {} '{}': stopped: {} after {}/{} controls", runningName(), endpoint_.inFlight()->label, reason,
                 running().controls_done, running().controls_total);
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
  const exec_status_t s =
      endpoint_.outcome(e.end_reason.empty() ? exec_status_t::STATE_DONE : exec_status_t::STATE_FAILED, e.end_reason);
  ++stats_.executed;
  if (!e.end_reason.empty()) ++stats_.stopped;
  spdlog::info("exec {} '{}': {} of motion, largest deviation {:.3f} m ({}){}", runningName(),
               endpoint_.inFlight()->label, fmt::format("{:.2f} s", e.motion_s), e.max_deviation_m,
               e.max_deviation_body.empty() ? "-" : e.max_deviation_body, goalInGripper(e));
  const int64_t based_on = endpoint_.inFlight()->start_state_id;
  endpoint_.hold(s);  // published once the observation is adopted
  active_.reset();
  observeAndReport(based_on);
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
  if (!ready_) observeAndReport(world_->state_id);
}

void Bridge::observeAndReport(int64_t based_on) {
  const msg::ExecEndpoint::InFlight* e = endpoint_.inFlight();
  const exec_status_t* final_status = e && e->held ? &*e->held : nullptr;
  const std::optional<Observation> seen = backend_->observe();
  if (!seen) {
    const std::string why = backend_->observationProblem();
    if (final_status) {
      spdlog::error("exec {}: no observation after it ({}): reported failed", final_status->exec_id, why);
      failReport("observation_lost");
    } else if (++start_complaints_ <= 3 || start_complaints_ % 100 == 0) {
      spdlog::warn("start state: no observation yet ({})", why);
    }
    return;
  }
  grtc_msgs::observed_state_t m;
  m.session_id = final_status ? final_status->session_id : "";
  m.exec_id = final_status ? final_status->exec_id : "";
  m.scene_id = scene_id_;
  m.based_on_state_id = based_on;
  m.observation_id = ++observation_seq_;
  m.observed_utime = clock_.wallUtime();
  for (int k = 0; k < 3; ++k) m.robot_pose[k] = seen->robot[k];
  m.num_objects = static_cast<int32_t>(seen->objects.size());
  for (const BodyPose& o : seen->objects) {
    m.object_names.push_back(o.name);
    m.object_poses.push_back({o.x, o.y, o.z, o.qw, o.qx, o.qy, o.qz});
  }
  Report r;
  r.observation = m;
  r.first_sent = r.last_sent = clock_.now();
  bus_.publish(ch::kObservedState, m);
  report_ = std::move(r);
}

void Bridge::failReport(const std::string& reason) {
  const msg::ExecEndpoint::InFlight* e = endpoint_.inFlight();
  if (!e || !e->held) return;
  exec_status_t s = *e->held;
  s.state = exec_status_t::STATE_FAILED;
  s.reason = reason;
  s.result_state_id = currentStateId();
  endpoint_.finish(s);
}

void Bridge::serviceReport() {
  Report& r = *report_;
  const Clock::time_point now = clock_.now();
  if (secondsBetween(r.first_sent, now) > config_.adopt_timeout_s) {
    spdlog::error("observation {}: not adopted by the state server within {:.1f} s (is grtc-sim running with --executor bridge?)",
                  r.observation.observation_id, config_.adopt_timeout_s);
    failReport("observation_not_adopted");
    report_.reset();
    return;
  }
  if (secondsBetween(r.last_sent, now) >= config_.resend_s) {
    r.last_sent = now;
    grtc_msgs::observed_state_t m = r.observation;
    bus_.publish(ch::kObservedState, m);
  }
}

void Bridge::publishBridgeStatus() {
  grtc_msgs::bridge_status_t m;
  m.backend = backend_->name();
  m.state = estop_latched_ ? grtc_msgs::bridge_status_t::STATE_ESTOP
            : active_      ? grtc_msgs::bridge_status_t::STATE_EXECUTING
                           : grtc_msgs::bridge_status_t::STATE_IDLE;
  m.session_id = session_.id;
  m.exec_id = active_ ? running().exec_id : "";
  m.controls_done = active_ ? running().controls_done : 0;
  m.controls_total = active_ ? running().controls_total : 0;
  const sim::Twist& t = limiter_.current();
  m.twist[0] = t.vx, m.twist[1] = t.vy, m.twist[2] = t.wz;
  m.deviation_m = active_ ? active_->max_deviation_m : 0.0;
  m.executed = stats_.executed;
  m.refused = endpoint_.stats().refused;
  m.last_refusal = endpoint_.lastRefusal();
  bus_.publish(ch::kBridgeStatus, m);
  next_bridge_status_ = after(clock_.now(), 1.0 / config_.status_rate_hz);
}

}  // namespace grtc::bridge
