// The reference driver for grtc-bridge's `lcm` backend, and a simulated robot
// behind it (docs/robot_driver.md); grtc-robot-sim is its thin main.
//
// What a lab's driver for its own base does, this does for a simulated one:
//   - takes base-frame twists (robot_twist_t on GRTC_ROBOT_TWIST), turns them
//     into the base's own commands (here: world-frame servo targets, with the
//     true yaw), brakes at once on `stop`;
//   - is its own watchdog: a command holds for min(valid_for_s,
//     command_timeout_s) after it arrived, then the base is stopped, whatever
//     the bridge does (crashed, hung, network gone);
//   - stands in for the motion capture: publishes mocap_t on GRTC_MOCAP (body
//     "robot" = the base body origin, and every object by its MJCF name).
// The world is a bridge::SimulatedRealWorld (real MuJoCo physics, optionally
// perturbed: docs/real_world.md) run at the clock's pace, one physics step per
// timestep of the scene, started from the given start state.
//
// A msg::Node: step() runs the physics steps whose time has come (checking
// the watchdog at each) and publishes a mocap frame when one is due; tests
// drive it on a MemoryBus and a FakeClock.
#pragma once

#include <cstdio>
#include <string>
#include <vector>

#include "grtc/bridge/perturbation.h"
#include "grtc/bridge/real_world.h"
#include "grtc/common/clock.h"
#include "grtc/common/motion.h"
#include "grtc/messaging/bus.h"
#include "grtc/messaging/channels.h"
#include "grtc/messaging/node_loop.h"
#include "grtc/sim/world.h"
#include "grtc_msgs/robot_twist_t.hpp"
#include "grtc_msgs/scene_t.hpp"

namespace grtc::bridge {

/// The mocap body id of the base (LcmBackendConfig::robot_body).
inline constexpr const char* kMocapRobotBody = "robot";

struct RobotSimConfig {
  std::string scene_label;  ///< the scene file, for the log
  std::string twist_channel = msg::channel::kRobotTwist;
  std::string mocap_channel = msg::channel::kMocap;
  double mocap_rate_hz = 100.0;   ///< at most 1000
  double command_timeout_s = 0.2; ///< a command holds at most this long (or its valid_for_s if smaller)
  double max_linear_mps = 0.5;    ///< the base's own limit |(vx, vy)| (beyond: scaled down)
  double max_angular_rps = 1.0;   ///< the base's own limit |wz| (beyond: clamped)
  std::string pose_log;           ///< "" for none; else one line per mocap frame
};
/// Throws InputError naming the flag unless every value is usable.
void validate(const RobotSimConfig& config);

class RobotSimDriver final : public msg::Node {
 public:
  struct Stats {
    long long commands = 0;        ///< robot_twist_t received
    long long stop_commands = 0;   ///< of which with stop = true
    long long clamped = 0;         ///< commands beyond the base's limits, scaled down
    long long watchdog_stops = 0;  ///< a moving base stopped because its command expired
    long long mocap_frames = 0;
    long long steps = 0;           ///< physics steps run
    double wall_s = 0;             ///< clock time from the first step() to the stop
    long long violations = 0;
    std::string violation;         ///< the first one's name
  };

  /// `start`: the planner's snapshot to start from (the scene's start state).
  /// Subscribes on `bus` (which must outlive the driver). Time comes from
  /// `clock` (default: the bus's). Throws InputError on a bad config, scene
  /// or pose log.
  RobotSimDriver(msg::Bus& bus, RobotSimConfig config, const std::string& mjcf, const Perturbation& perturbation,
                 const sim::Snapshot& start);
  RobotSimDriver(msg::Bus& bus, RobotSimConfig config, const std::string& mjcf, const Perturbation& perturbation,
                 const sim::Snapshot& start, const Clock& clock);
  ~RobotSimDriver() override;
  RobotSimDriver(const RobotSimDriver&) = delete;
  RobotSimDriver& operator=(const RobotSimDriver&) = delete;

  /// The physics steps due at the clock's now (at most 0.1 s of them at
  /// once; further behind, the lost time is skipped, not caught up) and the
  /// mocap frame if one is due. Returns the time until the next of them.
  Clock::duration step() override;
  /// Brakes the base (a real driver brakes on the way out too).
  void requestStop() override;

  double timestep() const { return dt_; }
  const std::string& sceneId() const { return scene_id_; }
  const SimulatedRealWorld& world() const { return world_; }
  /// The base-frame twist held (zero: stopped).
  const Twist& commanded() const { return base_; }
  const Stats& stats() const { return stats_; }

 private:
  void onTwist(const grtc_msgs::robot_twist_t& m);
  void onScene(const grtc_msgs::scene_t& m);
  /// Holds a base-frame twist: the base's servos get it in the world frame,
  /// turned by the true yaw. `why` names what stopped the base when `base`
  /// is zero (for the log).
  void command(const Twist& base, const char* why = "zero twist");
  void stepOnce(Clock::time_point now);
  void noteViolation(sim::Violation v);
  void publishMocap();

  msg::Bus& bus_;
  const Clock& clock_;
  RobotSimConfig config_;
  std::string scene_id_, warned_scene_;
  SimulatedRealWorld world_;
  double dt_ = 0.008;
  Twist base_{};
  Clock::time_point last_command_{};
  double expires_after_s_ = 0;
  bool stopped_by_watchdog_ = false;
  Pose2 segment_start_;          ///< where the current motion began
  long long segment_steps_ = 0;  ///< physics steps driven since then
  bool violated_ = false;
  bool started_ = false;
  Clock::time_point first_step_{}, next_step_{}, next_frame_{};
  long long behind_warnings_ = 0;
  std::FILE* pose_log_ = nullptr;
  Stats stats_;
  std::vector<msg::Subscription> subs_;  ///< last: ends first
};

}  // namespace grtc::bridge
