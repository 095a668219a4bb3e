// The state server (grtc-sim) as a library: it owns the authoritative world of
// one scene, publishes the scene and the world state, and executes verified
// plans sent on GRTC_EXEC_REQUEST, or, with a robot bridge, adopts the states
// the bridge observes (docs/sim_server.md).
//
// A msg::Node, single-threaded: the owner hands it the bus's messages and
// calls step() (msg::runNode does both; tests call them themselves, on a
// MemoryBus and a FakeClock). Execution proceeds in slices between steps, so
// the periodic publishing keeps going while a plan runs. The request/status
// protocol is msg::ExecEndpoint's; the server is its runner (the physics).
// Time, for every period and pace, comes from the injected clock.
#pragma once

#include <chrono>
#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "grtc/common/clock.h"
#include "grtc/messaging/bus.h"
#include "grtc/messaging/exec_endpoint.h"
#include "grtc/messaging/node_loop.h"
#include "grtc/planner/plan.h"
#include "grtc/sim/scene.h"
#include "grtc/sim/world.h"
#include "grtc_msgs/exec_request_t.hpp"
#include "grtc_msgs/exec_status_t.hpp"
#include "grtc_msgs/observed_state_t.hpp"
#include "grtc_msgs/scene_t.hpp"
#include "grtc_msgs/world_state_t.hpp"

namespace grtc::sim_server {

/// A scene as the server serves it: the MJCF text travels in scene_t.
struct ServedScene {
  std::string mjcf;
  std::string label;     ///< the file name (scene_t.name, messages)
  std::string scene_id;  ///< msg::sceneIdOf(mjcf)
  std::shared_ptr<const sim::Scene> scene;
};

/// Loads `mjcf` with Scene::loadString(mjcf, label); throws InputError naming
/// `label` on a bad scene or one too large for a scene_t.
ServedScene serveScene(std::string mjcf, std::string label);
/// Reads and loads a scene file; throws InputError naming the file.
ServedScene serveSceneFile(const std::string& path);

struct SimServerConfig {
  double state_rate_hz = 2.0;   ///< world state re-published at this rate (0: only on change)
  /// A changed state goes out again this soon (with state_rate_hz > 0): a
  /// lost copy of a new state costs this, not a whole period.
  double state_repeat_s = 0.1;
  double scene_period_s = 1.0;  ///< scene re-published this often (0: only at start); a 5.9 kB scene is 5 IP fragments on Ethernet
  double pace = 0.0;            ///< 0: execute as fast as possible; 1: real time; 2: twice as fast
  std::string state_file;       ///< "" for none; else resumed from and written after every change
  std::string source = "sim";   ///< world_state_t.source of states it simulated
  /// "sim": executes GRTC_EXEC_REQUEST itself. "bridge": a robot bridge
  /// executes; the server only adopts its observations (GRTC_OBSERVED_STATE).
  std::string executor = "sim";
  size_t remembered_execs = 64; ///< final statuses kept to answer repeated requests
  double max_plan_s = 3600.0;   ///< longer plans (sum of durations) are refused: "plan_too_long"
  double slice_s = 0.02;        ///< unpaced: clock time spent executing per step()
  double status_period_s = 0.1; ///< RUNNING statuses at most this often (and once a second without progress)
};
/// Throws InputError naming the field unless every value is usable.
void validate(const SimServerConfig& config);

class SimServer final : public msg::Node, private msg::ExecEndpoint::Runner {
 public:
  struct Stats {
    long long executed = 0;  ///< requests accepted and run (done or failed)
    long long failed = 0;    ///< of which stopped by a violation
    long long refused = 0;
    long long repeated = 0;  ///< already executed (or running): status re-sent
    long long adopted = 0;   ///< observations adopted as the current state
    long long ignored_observations = 0;  ///< stale, busy, other scene, malformed
  };

  /// Subscribes to GRTC_EXEC_REQUEST on `bus` (which must outlive the server;
  /// give each server a bus of its own: a destroyed server's subscription
  /// stays on the bus, inert) and resumes from config.state_file if it holds a state of this scene.
  /// Time comes from `clock` (default: the bus's).
  /// Throws InputError on a bad config or an unwritable state file.
  SimServer(msg::Bus& bus, ServedScene scene, SimServerConfig config = {});
  SimServer(msg::Bus& bus, ServedScene scene, SimServerConfig config, const Clock& clock);
  ~SimServer() override;
  SimServer(const SimServer&) = delete;
  SimServer& operator=(const SimServer&) = delete;

  /// Publishes the scene and the current world state. step() calls it the
  /// first time if the owner has not.
  void start();
  /// Does what is due at the clock's now: the next slice of the running plan,
  /// the periodic scene and world state. Returns the time until the next duty
  /// (zero while an unpaced plan runs). Never waits.
  Clock::duration step() override;
  /// One turn of a loop of its own: dispatches what arrives within
  /// `timeout_ms` (less when a duty is due sooner), then step().
  void poll(int timeout_ms);

  const std::string& sceneId() const { return scene_.scene_id; }
  const sim::Scene& scene() const { return *scene_.scene; }
  const std::shared_ptr<const sim::Scene>& scenePtr() const { return scene_.scene; }
  /// The committed state (what the last world_state_t carried).
  int64_t stateId() const { return state_id_; }
  sim::Snapshot snapshot() const;
  const std::string& violation() const { return committed_.violation; }
  bool executing() const { return run_.has_value(); }
  /// True when the state came from config.state_file.
  bool resumed() const { return resumed_; }
  Stats stats() const;

 private:
  /// The physics side of the execution in flight (its status is the endpoint's).
  struct Run {
    planner::Plan plan;
    std::vector<double> end_s;        ///< plan time at the end of each control
    size_t next = 0;
  };

  // msg::ExecEndpoint::Runner
  std::optional<msg::ExecRefusal> admit(const grtc_msgs::exec_request_t& req) override;
  int64_t currentStateId() const override { return state_id_; }
  void begin(const grtc_msgs::exec_request_t& req) override;

  void onObservedState(const grtc_msgs::observed_state_t& m);
  void advance();
  void finish(int8_t state, const std::string& reason);
  /// state_id + 1, committed message rebuilt from the world, published, saved.
  void commit(const std::string& violation, const std::string& source);
  void commit(const std::string& violation) { commit(violation, config_.source); }
  void publishState();
  void publishScene();
  /// When the next control of a paced run is due.
  Clock::time_point paceDue() const;

  bool loadStateFile();
  void saveStateFile(bool throw_on_error);

  msg::Bus& bus_;
  const Clock& clock_;
  ServedScene scene_;
  SimServerConfig config_;
  std::unique_ptr<sim::World> world_;
  grtc_msgs::scene_t scene_msg_;
  grtc_msgs::world_state_t committed_;
  int64_t state_id_ = 1;
  bool resumed_ = false;
  bool started_ = false;
  msg::ExecEndpoint endpoint_;
  std::optional<Run> run_;
  /// The last observation adopted: its sender and id (repeats are not adopted twice).
  std::string adopted_sender_;
  int64_t adopted_observation_ = 0;
  int64_t adopted_state_id_ = 0;
  std::optional<grtc_msgs::exec_status_t> interrupted_;  ///< from the state file, published by start()
  Stats stats_;
  Clock::time_point next_state_pub_{}, next_scene_pub_{};
  int save_failures_ = 0;
  std::vector<msg::Subscription> subs_;  ///< last: ends before the rest of the server
};

}  // namespace grtc::sim_server
