// grtc-viewer's node: follows a session's world on the bus and hands every
// new state to a display (a GLFW window in grtc-viewer, glfw_view.h).
//
// The scene comes on GRTC_SCENE from the state server (re-published every
// 2 s, so a viewer started late gets it), the states on GRTC_WORLD_STATE;
// states of another scene are ignored until that scene arrives.
#pragma once

#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "grtc/messaging/bus.h"
#include "grtc/messaging/node_loop.h"
#include "grtc/sim/scene.h"
#include "grtc/sim/world.h"
#include "grtc_msgs/scene_t.hpp"
#include "grtc_msgs/world_state_t.hpp"

namespace grtc::viewer {

/// Where the node's pictures go.
class Display {
 public:
  virtual ~Display() = default;
  /// A (new) scene: every later show() is of it.
  virtual void setScene(std::shared_ptr<const sim::Scene> scene) = 0;
  /// Draws the world's state `state_id` (after mj_forward); `caption` says which.
  virtual void show(const sim::World& world, int64_t state_id, const std::string& caption) = 0;
  /// Redraws and handles the window's events; called every step.
  virtual void refresh() = 0;
  /// True once the display wants the node to end (window closed, screenshots done).
  virtual bool done() const = 0;
};

class ViewerNode : public msg::Node {
 public:
  ViewerNode(msg::Bus& bus, Display& display);
  /// Draws the latest state if a new one arrived, refreshes the display.
  Clock::duration step() override;
  bool finished() const override { return stopRequested() || display_.done(); }

  /// The state last shown (0: none yet).
  int64_t shownStateId() const { return shown_state_id_; }

 private:
  void onScene(const grtc_msgs::scene_t& m);
  void onWorldState(const grtc_msgs::world_state_t& m);

  Display& display_;
  std::string scene_id_;
  std::shared_ptr<const sim::Scene> scene_;
  std::unique_ptr<sim::World> world_;
  std::optional<grtc_msgs::world_state_t> pending_;  ///< the newest state not drawn yet
  int64_t shown_state_id_ = 0;
  std::vector<msg::Subscription> subs_;  ///< last: ends before what its handlers use
};

/// The frame period the viewer asks for (about 30 Hz).
inline constexpr std::chrono::milliseconds kFramePeriod{33};

}  // namespace grtc::viewer
