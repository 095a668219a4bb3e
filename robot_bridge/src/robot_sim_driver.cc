#include "grtc/bridge/robot_sim_driver.h"

#include <fmt/format.h>
#include <spdlog/spdlog.h>

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstring>

#include "grtc/common/errors.h"
#include "grtc/messaging/convert.h"
#include "grtc_msgs/mocap_t.hpp"

namespace grtc::bridge {

namespace {

bool isZero(const Twist& t) { return t.vx == 0 && t.vy == 0 && t.wz == 0; }

/// Base frame (vx forward, vy left) -> world frame, for a base at `yaw`.
Twist baseToWorld(const Twist& b, double yaw) {
  const double c = std::cos(yaw), s = std::sin(yaw);
  return {c * b.vx - s * b.vy, s * b.vx + c * b.vy, b.wz};
}

/// Physics steps run at once at most (0.1 s at 8 ms) before the clock is given up.
constexpr int kMaxStepsAtOnce = 13;

}  // namespace

void validate(const RobotSimConfig& c) {
  requirePositive(c.mocap_rate_hz, "--mocap-rate");
  if (c.mocap_rate_hz > 1000) throw InputError(fmt::format("--mocap-rate: at most 1000 Hz, got {}", c.mocap_rate_hz));
  requirePositive(c.command_timeout_s, "--command-timeout");
  requirePositive(c.max_linear_mps, "--max-linear");
  requirePositive(c.max_angular_rps, "--max-angular");
  if (c.twist_channel.empty()) throw InputError("--twist-channel: must not be empty");
  if (c.mocap_channel.empty()) throw InputError("--mocap-channel: must not be empty");
}

RobotSimDriver::RobotSimDriver(msg::Bus& bus, RobotSimConfig config, const std::string& mjcf,
                               const Perturbation& perturbation, const sim::Snapshot& start)
    : RobotSimDriver(bus, std::move(config), mjcf, perturbation, start, bus.clock()) {}

RobotSimDriver::RobotSimDriver(msg::Bus& bus, RobotSimConfig config, const std::string& mjcf,
                               const Perturbation& perturbation, const sim::Snapshot& start, const Clock& clock)
    : bus_(bus), clock_(clock), config_((validate(config), std::move(config))), scene_id_(msg::sceneIdOf(mjcf)),
      world_(mjcf, config_.scene_label, perturbation) {
  dt_ = world_.world().model()->opt.timestep;
  const sim::Violation v = world_.reset(start);
  if (v != sim::Violation::kNone) noteViolation(v);
  if (!config_.pose_log.empty()) {
    pose_log_ = std::fopen(config_.pose_log.c_str(), "w");
    if (!pose_log_)
      throw InputError(fmt::format("--pose-log {}: cannot open ({})", config_.pose_log, std::strerror(errno)));
    std::fprintf(pose_log_,
                 "# capture_utime_us x_m y_m yaw_rad cmd_vx_mps cmd_vy_mps cmd_wz_rps (mocap '%s', base-frame command held)\n",
                 kMocapRobotBody);
  }
  subs_.push_back(bus_.subscribe<grtc_msgs::robot_twist_t>(config_.twist_channel, [this](const auto& m) { onTwist(m); }));
  subs_.push_back(bus_.subscribe<grtc_msgs::scene_t>(msg::channel::kScene, [this](const auto& m) { onScene(m); }));
}

RobotSimDriver::~RobotSimDriver() {
  if (pose_log_) std::fclose(pose_log_);
}

Clock::duration RobotSimDriver::step() {
  const Clock::duration step = std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(dt_));
  Clock::time_point now = clock_.now();
  if (!started_) {
    started_ = true;
    first_step_ = now;
    next_step_ = now + step;
    next_frame_ = now;
  }
  // Physics at the clock's pace: every step whose time has come, at most
  // 0.1 s of them at once; further behind, the clock is given up, not caught up.
  for (int n = 0; now >= next_step_ && n < kMaxStepsAtOnce; ++n) {
    stepOnce(now);
    ++stats_.steps;
    next_step_ += step;
  }
  if (now >= next_step_) {
    if (++behind_warnings_ <= 5 || behind_warnings_ % 100 == 0)
      spdlog::warn("physics fell {:.3f} s behind real time; skipping ahead (#{})", secondsBetween(next_step_, now),
                   behind_warnings_);
    next_step_ = now + step;
  }
  now = clock_.now();
  if (now >= next_frame_) {
    publishMocap();
    next_frame_ = after(next_frame_, 1.0 / config_.mocap_rate_hz);
    if (next_frame_ <= now) next_frame_ = after(now, 1.0 / config_.mocap_rate_hz);
  }
  return std::max(std::min(next_step_, next_frame_) - clock_.now(), Clock::duration::zero());
}

void RobotSimDriver::requestStop() {
  msg::Node::requestStop();
  command({}, "exit");
  if (started_) stats_.wall_s = secondsSince(clock_, first_step_);
}

void RobotSimDriver::onTwist(const grtc_msgs::robot_twist_t& m) {
  const Clock::time_point now = clock_.now();
  ++stats_.commands;
  Twist base = m.stop ? Twist{} : Twist{m.vx, m.vy, m.wz};
  if (m.stop) ++stats_.stop_commands;
  // The driver's own limits: the bridge keeps far below them; anything
  // beyond is scaled down (direction kept), as a base controller saturates.
  const double linear = std::hypot(base.vx, base.vy);
  if (linear > config_.max_linear_mps || std::abs(base.wz) > config_.max_angular_rps) {
    if (++stats_.clamped <= 5 || stats_.clamped % 100 == 0)
      spdlog::warn("command ({:.3f}, {:.3f}, {:.3f}) from {} beyond the limits {:.2f} m/s, {:.2f} rad/s: scaled down (#{})",
                   base.vx, base.vy, base.wz, m.header.sender_id, config_.max_linear_mps, config_.max_angular_rps,
                   stats_.clamped);
    if (linear > config_.max_linear_mps)
      base.vx *= config_.max_linear_mps / linear, base.vy *= config_.max_linear_mps / linear;
    base.wz = std::clamp(base.wz, -config_.max_angular_rps, config_.max_angular_rps);
  }
  last_command_ = now;
  // Held at most valid_for_s, and never longer than our own timeout.
  expires_after_s_ = std::min(m.valid_for_s, config_.command_timeout_s);
  if (stopped_by_watchdog_ && !isZero(base)) {
    spdlog::info("commands again from {} after the watchdog stop", m.header.sender_id);
    stopped_by_watchdog_ = false;
  }
  command(base, m.stop ? "stop" : "zero twist");
}

void RobotSimDriver::onScene(const grtc_msgs::scene_t& m) {
  if (m.scene_id == scene_id_ || m.scene_id == warned_scene_) return;
  warned_scene_ = m.scene_id;
  spdlog::warn("the state server serves scene {} ({}), this robot simulates {} ({}): the mocap bodies may not be the "
               "ones the bridge expects",
               m.scene_id, m.name, scene_id_, config_.scene_label);
}

void RobotSimDriver::command(const Twist& base, const char* why) {
  const Pose2 p = world_.world().robotPose();
  if (isZero(base_) && !isZero(base)) {
    segment_start_ = p;
    segment_steps_ = 0;
  } else if (!isZero(base_) && isZero(base)) {
    // One line per motion: how long the base was driven and how far it went
    // (the time between the first command and the stop, in physics steps).
    spdlog::info("base stopped ({}) after {} steps ({:.3f} s) of commanded motion, {:.4f} m from where it started", why,
                 segment_steps_, static_cast<double>(segment_steps_) * dt_,
                 std::hypot(p.x - segment_start_.x, p.y - segment_start_.y));
  }
  base_ = base;
  world_.command(baseToWorld(base_, p.yaw));
}

void RobotSimDriver::stepOnce(Clock::time_point now) {
  if (!isZero(base_) && secondsBetween(last_command_, now) > expires_after_s_) {
    const double age = secondsBetween(last_command_, now);
    const Pose2 p = world_.world().robotPose();
    spdlog::warn("watchdog: no command for {:.3f} s, stopping (held {:.3f} s at most; base at x {:.4f} y {:.4f} yaw {:.4f})",
                 age, expires_after_s_, p.x, p.y, p.yaw);
    command({}, "watchdog");
    ++stats_.watchdog_stops;
    stopped_by_watchdog_ = true;
  } else if (base_.wz != 0) {
    // A base holds its twist in its own frame: while it turns, the world-frame
    // servo targets turn with it.
    command(base_);
  }
  if (!isZero(base_)) ++segment_steps_;
  const sim::Violation v = world_.advance(dt_);
  if (v != sim::Violation::kNone && !violated_) noteViolation(v);
}

void RobotSimDriver::noteViolation(sim::Violation v) {
  violated_ = true;
  ++stats_.violations;
  if (stats_.violation.empty()) stats_.violation = std::string(sim::violationName(v));
  const Pose2 p = world_.world().robotPose();
  spdlog::error("violation: {} at sim time {:.3f} s (base at x {:.4f} y {:.4f} yaw {:.4f}); the world is frozen, "
                "mocap frames go on",
                sim::violationName(v), world_.world().data()->time, p.x, p.y, p.yaw);
}

void RobotSimDriver::publishMocap() {
  const Observation seen = world_.observe();
  grtc_msgs::mocap_t m;
  m.capture_utime = clock_.wallUtime();
  m.num_bodies = static_cast<int32_t>(seen.objects.size() + 1);
  const double yaw = seen.robot[2];
  m.body_ids.push_back(kMocapRobotBody);
  m.poses.push_back({seen.robot[0], seen.robot[1], 0.0, std::cos(0.5 * yaw), 0.0, 0.0, std::sin(0.5 * yaw)});
  for (const BodyPose& o : seen.objects) {
    m.body_ids.push_back(o.name);
    m.poses.push_back({o.x, o.y, o.z, o.qw, o.qx, o.qy, o.qz});
  }
  bus_.publish(config_.mocap_channel, m);
  ++stats_.mocap_frames;
  if (pose_log_) {
    std::fprintf(pose_log_, "%lld %.6f %.6f %.6f %.4f %.4f %.4f\n", static_cast<long long>(m.capture_utime), seen.robot[0],
                 seen.robot[1], yaw, base_.vx, base_.vy, base_.wz);
    std::fflush(pose_log_);
  }
}

}  // namespace grtc::bridge
