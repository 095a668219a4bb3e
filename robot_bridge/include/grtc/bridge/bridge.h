// grtc-bridge as a library: executes accepted plans on a robot backend,
// safely, and reports what the world really did (docs/bridge.md).
//
// Whatever it is sent, the bridge refuses plans from anyone but the
// coordinator of the current session, plans planned from a state that is not
// the current one, stale requests, plans over the twist limits or leaving the
// workspace, and plans its own re-simulation finds invalid. While a plan runs
// it ramps commands within the acceleration limits, stops on the e-stop
// (latched until reset), when the coordinator falls silent (watchdog), when
// observations stop, and, closed loop, when the observed state deviates from
// the plan's expected states by more than a threshold. After every execution
// it lets the world settle, observes it and has the state server adopt the
// observation before it reports the execution's end: the coordinator then
// plans from what the robot saw, not from what the planner predicted.
//
// A msg::Node, single-threaded like the state server: the owner hands it the
// bus's messages and calls step() (msg::runNode; tests on a MemoryBus and a
// FakeClock call both themselves). The request/status protocol is
// msg::ExecEndpoint's; the bridge is its runner (its safety checks, the
// backend's execution). Every timeout, rate and pace reads the injected clock.
#pragma once

#include <chrono>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "grtc/bridge/backend.h"
#include "grtc/bridge/safety.h"
#include "grtc/common/clock.h"
#include "grtc/messaging/bus.h"
#include "grtc/messaging/exec_endpoint.h"
#include "grtc/messaging/node_loop.h"
#include "grtc/planner/plan.h"
#include "grtc/sim/world.h"
#include "grtc_msgs/bridge_status_t.hpp"
#include "grtc_msgs/estop_t.hpp"
#include "grtc_msgs/exec_request_t.hpp"
#include "grtc_msgs/exec_status_t.hpp"
#include "grtc_msgs/observed_state_t.hpp"
#include "grtc_msgs/scene_t.hpp"
#include "grtc_msgs/session_status_t.hpp"
#include "grtc_msgs/world_state_t.hpp"

namespace grtc::bridge {

struct BridgeConfig {
  SafetyLimits limits;
  double tick_s = 0.016;            ///< command period (2 physics steps; 62.5 Hz to a driver)
  /// Closed loop: stop when an observed position (base or any object) is
  /// further than this from the plan's expected state. 0: open loop.
  double deviation_limit_m = 0.05;
  double watchdog_s = 1.5;          ///< coordinator silent this long while executing: stop
  double session_timeout_s = 5.0;   ///< coordinator silent this long: no current session
  std::string session_id;           ///< "" = the running session seen on GRTC_SESSION_STATUS
  double settle_s = 0.2;            ///< after a plan: held still this long before observing
  double pace = 0.0;                ///< sim backend: 0 as fast as possible, 1 real time
  double status_rate_hz = 4.0;      ///< bridge_status_t (the bridge's heartbeat)
  double adopt_timeout_s = 5.0;     ///< the state server must adopt an observation within this
  double resend_s = 0.3;            ///< observation re-sent this often until adopted
  double slice_s = 0.02;            ///< unpaced: clock time spent executing per step()
  size_t remembered_execs = 64;     ///< final statuses kept to answer repeated requests
};
/// Throws InputError naming the field unless every value is usable.
void validate(const BridgeConfig& config);

class Bridge final : public msg::Node, private msg::ExecEndpoint::Runner {
 public:
  struct Stats {
    long long executed = 0;   ///< plans run to the end or stopped
    long long stopped = 0;    ///< of which stopped early (deviation, e-stop, watchdog, violation)
    long long refused = 0;
    long long observations = 0;  ///< observations adopted by the state server
    double max_deviation_m = 0;  ///< largest deviation seen in any execution
  };

  /// Subscribes on `bus` (which must outlive the bridge; one bridge per bus).
  /// Time comes from `clock` (default: the bus's). Throws InputError on a bad config.
  Bridge(msg::Bus& bus, std::unique_ptr<RobotBackend> backend, BridgeConfig config);
  Bridge(msg::Bus& bus, std::unique_ptr<RobotBackend> backend, BridgeConfig config, const Clock& clock);
  ~Bridge() override;
  Bridge(const Bridge&) = delete;
  Bridge& operator=(const Bridge&) = delete;

  /// Does what is due at the clock's now: starts the backend once the scene
  /// and state are known, runs due ticks, re-sends or gives up an
  /// observation, publishes the heartbeat. Returns the time until the next
  /// duty. Never waits.
  Clock::duration step() override;
  /// Brakes the robot (a stop signal); the loop ends.
  void requestStop() override;
  /// One turn of a loop of its own: dispatches what arrives within
  /// `timeout_ms` (less when a tick is due), then step().
  void poll(int timeout_ms);

  bool executing() const { return active_.has_value(); }
  bool estopLatched() const { return estop_latched_; }
  /// The start state was observed and adopted: plans may come.
  bool ready() const { return ready_; }
  Stats stats() const;
  const RobotBackend& backend() const { return *backend_; }
  const std::string& currentSession() const { return session_.id; }

 private:
  enum class Phase { kRunning, kSettling };
  /// The robot's side of the execution in flight (its status is the endpoint's).
  struct Execution {
    planner::Plan plan;
    Phase phase = Phase::kRunning;
    size_t control = 0;            ///< index of the control running
    double in_control_s = 0;       ///< time into it
    double motion_s = 0;           ///< plan time done (for pacing)
    double settle_left_s = 0;
    std::string end_reason;        ///< "" = ran to the end
    double max_deviation_m = 0;
    std::string max_deviation_body;  ///< "robot" or the object that deviated most
    std::optional<Observation> last_seen;  ///< for the end-of-execution log line
    Clock::time_point paced_from;  ///< paced: the clock time of plan time 0
  };
  /// What admit() worked out, for begin().
  struct Admitted {
    planner::Plan plan;
    sim::Snapshot start;
  };
  /// An observation waiting for the state server to adopt it.
  struct Report {
    grtc_msgs::observed_state_t observation;
    Clock::time_point first_sent, last_sent;
  };
  struct Session {
    std::string id, coordinator;
    Clock::time_point last_heard;
    bool final = false;
  };

  // msg::ExecEndpoint::Runner
  std::optional<msg::ExecRefusal> admit(const grtc_msgs::exec_request_t& req) override;
  int64_t currentStateId() const override { return world_ ? world_->state_id : 0; }
  void begin(const grtc_msgs::exec_request_t& req) override;

  void onScene(const grtc_msgs::scene_t& m);
  void onWorldState(const grtc_msgs::world_state_t& m);
  void onSessionStatus(const grtc_msgs::session_status_t& m);
  void onEstop(const grtc_msgs::estop_t& m);
  /// "" if the plan is valid in the planner's model and stays in the workspace.
  std::string checkExpected(const sim::Snapshot& start, const planner::Plan& plan, std::string& detail);

  /// The status of the execution in flight (while active_ or its report).
  const grtc_msgs::exec_status_t& running() const { return endpoint_.inFlight()->status; }
  std::string runningName() const;
  void beginIfReady();
  void runDueTicks(Clock::time_point& next);
  void tick();
  void runTick(Execution& e);
  void stop(const std::string& reason);
  void settleTick(Execution& e);
  std::string goalInGripper(const Execution& e) const;
  /// Observes and publishes the observation; the final status the endpoint
  /// holds (none at start) goes out once it is adopted.
  void observeAndReport(int64_t based_on);
  /// The held final status, failed for `reason` now (no adopted observation).
  void failReport(const std::string& reason);
  void serviceReport();
  void publishBridgeStatus();
  bool sessionCurrent(const Clock::time_point& now) const;

  msg::Bus& bus_;
  const Clock& clock_;
  std::unique_ptr<RobotBackend> backend_;
  BridgeConfig config_;
  TwistLimiter limiter_;

  std::string mjcf_, scene_label_, scene_id_;
  std::shared_ptr<const sim::Scene> scene_;
  std::unique_ptr<sim::World> expected_;   ///< the planner's model, stepped beside the robot
  std::optional<grtc_msgs::world_state_t> world_;
  Workspace workspace_;
  Session session_;
  bool estop_latched_ = false;
  bool ready_ = false;
  msg::ExecEndpoint endpoint_;
  std::optional<Admitted> admitted_;
  std::optional<Execution> active_;
  std::optional<Report> report_;
  int64_t observation_seq_ = 0;
  int start_complaints_ = 0;  ///< "no observation yet" warnings at start
  Stats stats_;
  Clock::time_point next_bridge_status_{};
  std::vector<msg::Subscription> subs_;  ///< last: ends before the rest of the bridge
};

}  // namespace grtc::bridge
