// What the coordinator knows of the state server and the robot bridge: the
// scene (from GRTC_SCENE, the MJCF text itself), the latest world state
// (GRTC_WORLD_STATE) and whether the bridge is alive (GRTC_BRIDGE_STATUS).
// Once the session starts, its scene is kept: a server that changes scenes
// later is logged and ignored.
//
// Threads: any; one lock of its own.
#pragma once

#include <cstdint>
#include <memory>
#include <mutex>
#include <optional>
#include <string>

#include "grtc/common/clock.h"
#include "grtc/coordinator/enums.h"
#include "grtc/sim/scene.h"
#include "grtc/sim/world.h"
#include "grtc_msgs/scene_t.hpp"
#include "grtc_msgs/world_state_t.hpp"

namespace grtc::coordinator {

/// A world state the state server published.
struct WorldAt {
  int64_t state_id = 0;
  sim::Snapshot snapshot;
};

class SystemView {
 public:
  SystemView(ExecutorKind executor, std::string session_id, bool verbose = true);

  /// Throws InputError (counted as rejected by the bus) for a scene whose id
  /// does not match its MJCF or that does not load.
  void onScene(const grtc_msgs::scene_t& m);
  /// Throws InputError for a snapshot that does not fit the scene. Older
  /// states of the same sender are ignored.
  void onWorldState(const grtc_msgs::world_state_t& m);
  void onBridgeStatus(Clock::time_point now);
  /// The session started on the current scene: it keeps it.
  void keepScene();

  std::shared_ptr<const sim::Scene> scene() const;
  std::string sceneId() const;
  std::string sceneName() const;
  std::optional<WorldAt> world() const;
  /// The server's id of `state` if it is the latest state published, else 0.
  int64_t stateIdOf(const sim::Snapshot& state) const;
  /// A GRTC_BRIDGE_STATUS within the last 2 s.
  bool bridgeAlive(Clock::time_point now) const;
  /// Scene and world state there; with a robot bridge, a state it observed
  /// and the bridge alive (the session starts from what the robot saw).
  bool startStateReady(Clock::time_point now) const;

 private:
  bool bridgeAliveLocked(Clock::time_point now) const;

  const ExecutorKind executor_;
  const std::string session_id_;
  const bool verbose_;
  mutable std::mutex mutex_;
  bool kept_ = false;
  std::shared_ptr<const sim::Scene> scene_;
  std::string scene_id_, scene_name_;
  std::optional<grtc_msgs::world_state_t> world_;
  std::optional<Clock::time_point> bridge_seen_;
};

}  // namespace grtc::coordinator
