// Where the bridge's commands go and its observations come from: a simulated
// real world in this process (`sim`) or a robot driver and a motion-capture
// system over LCM (`lcm`). docs/bridge.md.
#pragma once

#include <memory>
#include <optional>
#include <string>

#include "grtc/bridge/perturbation.h"
#include "grtc/bridge/real_world.h"
#include "grtc/common/clock.h"
#include "grtc/messaging/bus.h"
#include "grtc/sim/world.h"

namespace grtc::bridge {

class RobotBackend {
 public:
  virtual ~RobotBackend() = default;
  virtual std::string name() const = 0;
  /// True when time passes on its own (a real robot): the bridge paces its
  /// ticks by the clock. False: advance() is the time (simulation).
  virtual bool realTime() const = 0;
  /// The bridge knows the scene and the state server's current state: a
  /// simulated world starts from it; a real robot ignores it.
  virtual void begin(const std::string& mjcf, const std::string& label, const sim::Snapshot& state) = 0;
  virtual bool begun() const = 0;
  /// Holds a world-frame base twist (m/s, m/s, rad/s) until the next command.
  virtual void command(const sim::Twist& twist) = 0;
  /// Lets `dt_s` pass with the held command. Returns the violation the true
  /// world reports ("" if none, or if the backend cannot tell).
  virtual std::string advance(double dt_s) = 0;
  /// Brakes to zero at once (e-stop, watchdog, end of a plan).
  virtual void halt() = 0;
  /// The latest observation, or nothing when none is fresh.
  virtual std::optional<Observation> observe() = 0;
  /// Why observe() has nothing ("" when it has).
  virtual std::string observationProblem() const { return ""; }
  /// Truth, when the backend knows it (sim): for classifying outcomes.
  virtual std::optional<bool> goalGraspedTruth() const { return std::nullopt; }
};

/// The sim backend: a SimulatedRealWorld with `perturbation`.
std::unique_ptr<RobotBackend> makeSimBackend(Perturbation perturbation);

struct LcmBackendConfig {
  std::string twist_channel = "GRTC_ROBOT_TWIST";
  std::string mocap_channel = "GRTC_MOCAP";
  std::string robot_body = "robot";  ///< the base's body id in mocap_t
  double mocap_timeout_s = 0.5;      ///< an older frame is not fresh
  double command_valid_s = 0.2;      ///< robot_twist_t.valid_for_s: the driver's own watchdog
};
/// The lcm backend: robot_twist_t out, mocap_t in, on `bus`. A mocap frame's
/// age is its capture_utime against `clock`'s wall time (default: the bus's).
std::unique_ptr<RobotBackend> makeLcmBackend(msg::Bus& bus, LcmBackendConfig config);
std::unique_ptr<RobotBackend> makeLcmBackend(msg::Bus& bus, LcmBackendConfig config, const Clock& clock);

}  // namespace grtc::bridge
