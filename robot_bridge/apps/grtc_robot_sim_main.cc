// grtc-robot-sim: the reference driver for grtc-bridge's `lcm` backend, and a
// simulated robot behind it (docs/robot_driver.md).
//
// What a lab's driver for its own base does, this does for a simulated one:
//   - takes base-frame twists (robot_twist_t on GRTC_ROBOT_TWIST), turns them
//     into the base's own commands (here: world-frame servo targets, with the
//     true yaw), brakes at once on `stop`;
//   - is its own watchdog: a command holds for min(valid_for_s,
//     --command-timeout) after it arrived, then the base is stopped, whatever
//     the bridge does (crashed, hung, network gone);
//   - stands in for the motion capture: publishes mocap_t on GRTC_MOCAP (body
//     "robot" = the base body origin, and every object by its MJCF name).
// The world is a bridge::SimulatedRealWorld (real MuJoCo physics, optionally
// perturbed: docs/real_world.md) run in real time, one physics step per
// timestep of the scene, started from the scene's start state.
//
// Single-threaded: one loop dispatches LCM, steps physics when a step is due,
// checks the watchdog at every step and publishes mocap frames when due.
#include <CLI/CLI.hpp>
#include <fmt/format.h>
#include <fmt/ranges.h>
#include <spdlog/spdlog.h>

#include <algorithm>
#include <atomic>
#include <cerrno>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <memory>
#include <sstream>
#include <string>
#include <thread>

#include "grtc/bridge/perturbation.h"
#include "grtc/bridge/real_world.h"
#include "grtc/common/errors.h"
#include "grtc/common/stop_signals.h"
#include "grtc/common/tool_main.h"
#include "grtc/messaging/bus.h"
#include "grtc/messaging/lcm_bus.h"
#include "grtc/messaging/channels.h"
#include "grtc/messaging/convert.h"
#include "grtc/sim/scene.h"
#include "grtc/sim/world.h"
#include "grtc_msgs/mocap_t.hpp"
#include "grtc_msgs/robot_twist_t.hpp"
#include "grtc_msgs/scene_t.hpp"

namespace {

using namespace grtc;
using Clock = std::chrono::steady_clock;

struct Options {
  std::string scene;
  std::string perturbation = "none";
  unsigned seed = 1;
  std::string twist_channel = msg::channel::kRobotTwist;
  std::string mocap_channel = msg::channel::kMocap;
  double mocap_rate_hz = 100.0;
  double command_timeout_s = 0.2;
  double max_linear_mps = 0.5;
  double max_angular_rps = 1.0;
  std::string pose_log;
  std::string lcm_url;
  std::string id;
};

/// The mocap body id of the base (LcmBackendConfig::robot_body).
constexpr const char* kRobotBody = "robot";

double secondsSince(Clock::time_point t, Clock::time_point now) { return std::chrono::duration<double>(now - t).count(); }

Clock::duration seconds(double s) {
  return std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(s));
}

std::string readFile(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputError(fmt::format("--scene {}: cannot open ({})", path, std::strerror(errno)));
  std::ostringstream text;
  text << in.rdbuf();
  if (in.bad()) throw InputError(fmt::format("--scene {}: cannot read", path));
  return text.str();
}

bool isZero(const sim::Twist& t) { return t.vx == 0 && t.vy == 0 && t.wz == 0; }

/// Base frame (vx forward, vy left) -> world frame, for a base at `yaw`.
sim::Twist baseToWorld(const sim::Twist& b, double yaw) {
  const double c = std::cos(yaw), s = std::sin(yaw);
  return {c * b.vx - s * b.vy, s * b.vx + c * b.vy, b.wz};
}

class RobotSim {
 public:
  struct Stats {
    long long commands = 0;        ///< robot_twist_t received
    long long stop_commands = 0;   ///< of which with stop = true
    long long clamped = 0;         ///< commands beyond --max-linear / --max-angular, scaled down
    long long watchdog_stops = 0;  ///< a moving base stopped because its command expired
    long long mocap_frames = 0;
    long long steps = 0;           ///< physics steps run
    double wall_s = 0;             ///< wall time of run()
    long long violations = 0;
    std::string violation;         ///< the first one's name
  };

  /// `start`: the planner's snapshot to start from (the scene's start state).
  RobotSim(msg::Bus& bus, const Options& opt, const std::string& mjcf, bridge::Perturbation p, const sim::Snapshot& start)
      : bus_(bus), opt_(opt), scene_id_(msg::sceneIdOf(mjcf)), world_(mjcf, opt.scene, p) {
    dt_ = world_.world().model()->opt.timestep;
    const sim::Violation v = world_.reset(start);
    if (v != sim::Violation::kNone) noteViolation(v);
    if (!opt_.pose_log.empty()) {
      pose_log_ = std::fopen(opt_.pose_log.c_str(), "w");
      if (!pose_log_) throw InputError(fmt::format("--pose-log {}: cannot open ({})", opt_.pose_log, std::strerror(errno)));
      std::fprintf(pose_log_, "# capture_utime_us x_m y_m yaw_rad cmd_vx_mps cmd_vy_mps cmd_wz_rps (mocap '%s', base-frame command held)\n",
                   kRobotBody);
    }
    subs_.push_back(bus_.subscribe<grtc_msgs::robot_twist_t>(opt_.twist_channel, [this](const auto& m) { onTwist(m); }));
    subs_.push_back(bus_.subscribe<grtc_msgs::scene_t>(msg::channel::kScene, [this](const auto& m) { onScene(m); }));
  }
  ~RobotSim() {
    if (pose_log_) std::fclose(pose_log_);
  }
  RobotSim(const RobotSim&) = delete;
  RobotSim& operator=(const RobotSim&) = delete;

  double timestep() const { return dt_; }
  const std::string& sceneId() const { return scene_id_; }
  const bridge::SimulatedRealWorld& world() const { return world_; }
  const Stats& stats() const { return stats_; }

  void run(const std::atomic<bool>& stop) {
    const Clock::duration step = seconds(dt_);
    const Clock::duration frame = seconds(1.0 / opt_.mocap_rate_hz);
    const Clock::time_point t0 = Clock::now();
    Clock::time_point next_step = t0 + step, next_frame = t0;
    long long behind_warnings = 0;
    while (!stop.load()) {
      const Clock::time_point wake = std::min(next_step, next_frame);
      const Clock::duration wait = std::min<Clock::duration>(wake - Clock::now(), std::chrono::milliseconds(100));
      if (!bus_.dispatch(wait)) std::this_thread::sleep_for(std::chrono::milliseconds(1));

      // Physics in real time: every step whose time has come, at most 0.1 s
      // of them at once; further behind, the clock is given up, not caught up.
      Clock::time_point now = Clock::now();
      for (int n = 0; now >= next_step && n < 13; ++n) {
        stepOnce(now);
        ++stats_.steps;
        next_step += step;
      }
      if (now >= next_step) {
        if (++behind_warnings <= 5 || behind_warnings % 100 == 0)
          spdlog::warn("physics fell {:.3f} s behind real time; skipping ahead (#{})", secondsSince(next_step, now),
                       behind_warnings);
        next_step = now + step;
      }
      now = Clock::now();
      if (now >= next_frame) {
        publishMocap();
        next_frame += frame;
        if (next_frame <= now) next_frame = now + frame;
      }
    }
    // Leaving: the base is stopped (a real driver brakes here too).
    command({}, "exit");
    stats_.wall_s = secondsSince(t0, Clock::now());
  }

 private:
  void onTwist(const grtc_msgs::robot_twist_t& m) {
    const Clock::time_point now = Clock::now();
    ++stats_.commands;
    sim::Twist base = m.stop ? sim::Twist{} : sim::Twist{m.vx, m.vy, m.wz};
    if (m.stop) ++stats_.stop_commands;
    // The driver's own limits: the bridge keeps far below them; anything
    // beyond is scaled down (direction kept), as a base controller saturates.
    const double linear = std::hypot(base.vx, base.vy);
    if (linear > opt_.max_linear_mps || std::abs(base.wz) > opt_.max_angular_rps) {
      if (++stats_.clamped <= 5 || stats_.clamped % 100 == 0)
        spdlog::warn("command ({:.3f}, {:.3f}, {:.3f}) from {} beyond the limits {:.2f} m/s, {:.2f} rad/s: scaled down (#{})",
                     base.vx, base.vy, base.wz, m.header.sender_id, opt_.max_linear_mps, opt_.max_angular_rps,
                     stats_.clamped);
      if (linear > opt_.max_linear_mps) base.vx *= opt_.max_linear_mps / linear, base.vy *= opt_.max_linear_mps / linear;
      base.wz = std::clamp(base.wz, -opt_.max_angular_rps, opt_.max_angular_rps);
    }
    last_command_ = now;
    // Held at most valid_for_s, and never longer than our own timeout.
    expires_after_s_ = std::min(m.valid_for_s, opt_.command_timeout_s);
    if (stopped_by_watchdog_ && !isZero(base)) {
      spdlog::info("commands again from {} after the watchdog stop", m.header.sender_id);
      stopped_by_watchdog_ = false;
    }
    command(base, m.stop ? "stop" : "zero twist");
  }

  void onScene(const grtc_msgs::scene_t& m) {
    if (m.scene_id == scene_id_ || m.scene_id == warned_scene_) return;
    warned_scene_ = m.scene_id;
    spdlog::warn("the state server serves scene {} ({}), this robot simulates {} ({}): the mocap bodies may not be the "
                 "ones the bridge expects",
                 m.scene_id, m.name, scene_id_, opt_.scene);
  }

  /// Holds a base-frame twist: the base's servos get it in the world frame,
  /// turned by the true yaw.
  /// `why` names what stopped the base when `base` is zero (for the log).
  void command(const sim::Twist& base, const char* why = "zero twist") {
    const Pose2 p = world_.world().robotPose();
    if (isZero(base_) && !isZero(base)) {
      segment_start_ = p;
      segment_steps_ = 0;
    } else if (!isZero(base_) && isZero(base)) {
      // One line per motion: how long the base was driven and how far it went
      // (the time between the first command and the stop, in physics steps).
      spdlog::info("base stopped ({}) after {} steps ({:.3f} s) of commanded motion, {:.4f} m from where it started", why,
                   segment_steps_, segment_steps_ * dt_, std::hypot(p.x - segment_start_.x, p.y - segment_start_.y));
    }
    base_ = base;
    world_.command(baseToWorld(base_, p.yaw));
  }

  void stepOnce(Clock::time_point now) {
    if (!isZero(base_) && secondsSince(last_command_, now) > expires_after_s_) {
      const double age = secondsSince(last_command_, now);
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

  void noteViolation(sim::Violation v) {
    violated_ = true;
    ++stats_.violations;
    if (stats_.violation.empty()) stats_.violation = std::string(sim::violationName(v));
    const Pose2 p = world_.world().robotPose();
    spdlog::error("violation: {} at sim time {:.3f} s (base at x {:.4f} y {:.4f} yaw {:.4f}); the world is frozen, "
                  "mocap frames go on",
                  sim::violationName(v), world_.world().data()->time, p.x, p.y, p.yaw);
  }

  void publishMocap() {
    const bridge::Observation seen = world_.observe();
    grtc_msgs::mocap_t m;
    m.capture_utime = msg::nowUtime();
    m.num_bodies = static_cast<int32_t>(seen.objects.size() + 1);
    const double yaw = seen.robot[2];
    m.body_ids.push_back(kRobotBody);
    m.poses.push_back({seen.robot[0], seen.robot[1], 0.0, std::cos(0.5 * yaw), 0.0, 0.0, std::sin(0.5 * yaw)});
    for (const bridge::BodyPose& o : seen.objects) {
      m.body_ids.push_back(o.name);
      m.poses.push_back({o.x, o.y, o.z, o.qw, o.qx, o.qy, o.qz});
    }
    bus_.publish(opt_.mocap_channel, m);
    ++stats_.mocap_frames;
    if (pose_log_) {
      std::fprintf(pose_log_, "%lld %.6f %.6f %.6f %.4f %.4f %.4f\n", static_cast<long long>(m.capture_utime), seen.robot[0],
                   seen.robot[1], yaw, base_.vx, base_.vy, base_.wz);
      std::fflush(pose_log_);
    }
  }

  msg::Bus& bus_;
  const Options& opt_;
  std::string scene_id_, warned_scene_;
  bridge::SimulatedRealWorld world_;
  double dt_ = 0.008;
  sim::Twist base_{};  ///< the base-frame command held (zero: stopped)
  Clock::time_point last_command_{};
  double expires_after_s_ = 0;
  bool stopped_by_watchdog_ = false;
  Pose2 segment_start_;        ///< where the current motion began
  long long segment_steps_ = 0;  ///< physics steps driven since then
  bool violated_ = false;
  std::FILE* pose_log_ = nullptr;
  Stats stats_;
  std::vector<msg::Subscription> subs_;  ///< last: ends first
};

int run(const Options& opt) {
  requirePositive(opt.mocap_rate_hz, "--mocap-rate");
  if (opt.mocap_rate_hz > 1000) throw InputError(fmt::format("--mocap-rate: at most 1000 Hz, got {}", opt.mocap_rate_hz));
  requirePositive(opt.command_timeout_s, "--command-timeout");
  requirePositive(opt.max_linear_mps, "--max-linear");
  requirePositive(opt.max_angular_rps, "--max-angular");
  if (opt.twist_channel.empty()) throw InputError("--twist-channel: must not be empty");
  if (opt.mocap_channel.empty()) throw InputError("--mocap-channel: must not be empty");
  const auto presets = bridge::perturbationPresetNames();
  if (std::find(presets.begin(), presets.end(), opt.perturbation) == presets.end())
    throw InputError(fmt::format("--perturbation: unknown preset '{}' ({})", opt.perturbation, fmt::join(presets, ", ")));
  bridge::Perturbation p = bridge::perturbationPreset(opt.perturbation);
  p.seed = opt.seed;
  const std::string mjcf = readFile(opt.scene);
  // The planner's model of the scene (unperturbed): its start state is the
  // state server's, and the robot starts there.
  const sim::Snapshot start_state = sim::World(sim::Scene::loadString(mjcf, opt.scene)).snapshot();
  const std::string url = msg::resolveUrl(opt.lcm_url);
  const std::string id = opt.id.empty() ? msg::instanceId("robot-sim") : opt.id;
  auto lcm = msg::connect(url);
  msg::Bus bus(lcm, id);
  RobotSim robot(bus, opt, mjcf, p, start_state);
  installStopSignals();
  const Pose2 start = robot.world().world().robotPose();
  spdlog::info("{}: simulated robot in {} (scene id {}) on {}; twists from {}, mocap on {} at {:g} Hz; physics {:g} ms "
               "steps in real time; command timeout {:.3f} s; base at x {:.4f} y {:.4f} yaw {:.4f}",
               id, opt.scene, robot.sceneId(), url, opt.twist_channel, opt.mocap_channel, opt.mocap_rate_hz,
               1e3 * robot.timestep(), opt.command_timeout_s, start.x, start.y, start.yaw);
  spdlog::info("perturbation '{}': {}", opt.perturbation, robot.world().describe());
  robot.run(stopFlag());
  const auto& s = robot.stats();
  fmt::print(stderr,
             "grtc-robot-sim: stopped: {} commands received ({} stop, {} clamped), {} watchdog stops, {} violations{}, "
             "{} mocap frames, {:.2f} s simulated in {:.2f} s; {}\n",
             s.commands, s.stop_commands, s.clamped, s.watchdog_stops, s.violations,
             s.violation.empty() ? "" : " (first: " + s.violation + ")", s.mocap_frames, s.steps * robot.timestep(),
             s.wall_s, bus.countsSummary());
  return kExitOk;
}

}  // namespace

int main(int argc, char** argv) {
  msg::logToStderr("grtc-robot-sim");
  CLI::App app{
      "grtc-robot-sim: the reference robot driver for grtc-bridge --backend lcm, driving a simulated robot in real time\n"
      "(MuJoCo). Takes base-frame twists (robot_twist_t on GRTC_ROBOT_TWIST), stops the base when a command expires\n"
      "(min(valid_for_s, --command-timeout)) or says stop, and publishes motion-capture poses (mocap_t on GRTC_MOCAP:\n"
      "body 'robot' and every object). docs/robot_driver.md.\n"
      "Exit codes: 0 stopped by a signal, 2 bad input, 3 internal error."};
  Options opt;
  app.add_option("--scene", opt.scene, "scene MJCF file: the robot and objects start at its start state")->required();
  app.add_option("--perturbation", opt.perturbation, "none, mild or strong: how the world differs from the planner's (docs/real_world.md)")
      ->capture_default_str();
  app.add_option("--seed", opt.seed, "seed of the perturbation's draws")->capture_default_str();
  app.add_option("--twist-channel", opt.twist_channel, "robot_twist_t in")->capture_default_str();
  app.add_option("--mocap-channel", opt.mocap_channel, "mocap_t out")->capture_default_str();
  app.add_option("--mocap-rate", opt.mocap_rate_hz, "mocap frames per second, Hz")->capture_default_str();
  app.add_option("--command-timeout", opt.command_timeout_s,
                 "watchdog: a command holds at most this long (or its valid_for_s if smaller), s")
      ->capture_default_str();
  app.add_option("--max-linear", opt.max_linear_mps, "the base's own limit |(vx, vy)|, m/s (beyond: scaled down)")
      ->capture_default_str();
  app.add_option("--max-angular", opt.max_angular_rps, "the base's own limit |wz|, rad/s (beyond: clamped)")
      ->capture_default_str();
  app.add_option("--pose-log", opt.pose_log,
                 "write the base pose of every mocap frame and the command held to this file (one line per frame)");
  app.add_option("--lcm-url", opt.lcm_url, "default $LCM_DEFAULT_URL or " + std::string(msg::kProjectUrl));
  app.add_option("--id", opt.id, "sender id on the bus (default robot-sim-<host>-<pid>)");
  return runTool("grtc-robot-sim", app, argc, argv, [&] { return run(opt); });
}
