#include "grtc/viewer/viewer_node.h"

#include <fmt/format.h>
#include <mujoco/mujoco.h>
#include <spdlog/spdlog.h>

#include "grtc/messaging/channels.h"
#include "grtc/messaging/convert.h"

namespace grtc::viewer {

namespace ch = msg::channel;

ViewerNode::ViewerNode(msg::Bus& bus, Display& display) : display_(display) {
  subs_.push_back(bus.subscribe<grtc_msgs::scene_t>(ch::kScene, [this](const auto& m) { onScene(m); }));
  subs_.push_back(
      bus.subscribe<grtc_msgs::world_state_t>(ch::kWorldState, [this](const auto& m) { onWorldState(m); }));
}

void ViewerNode::onScene(const grtc_msgs::scene_t& m) {
  if (scene_ && m.scene_id == scene_id_) return;  // the periodic repeat
  // A scene that does not load is refused (counted) like any bad message.
  scene_ = sim::Scene::loadString(m.mjcf, m.name.empty() ? "scene" : m.name);
  scene_id_ = m.scene_id;
  world_ = std::make_unique<sim::World>(scene_);
  display_.setScene(scene_);
  shown_state_id_ = 0;
  if (pending_ && pending_->scene_id != scene_id_) pending_.reset();
  spdlog::info("scene {} ({})", m.name, m.scene_id);
}

void ViewerNode::onWorldState(const grtc_msgs::world_state_t& m) {
  if (m.scene_id != scene_id_ && scene_) return;  // another scene's
  if (pending_ && pending_->scene_id == m.scene_id && m.state_id < pending_->state_id) return;  // late
  pending_ = m;
}

Clock::duration ViewerNode::step() {
  if (scene_ && pending_ && pending_->scene_id == scene_id_ && pending_->state_id != shown_state_id_) {
    const grtc_msgs::world_state_t m = std::move(*pending_);
    pending_.reset();
    try {
      world_->restore(msg::snapshotOf(m, *scene_));
      mj_forward(world_->model(), world_->data());
      shown_state_id_ = m.state_id;
      const std::string caption = fmt::format("{}  state {} ({}, t = {:.2f} s){}{}", scene_->label(), m.state_id,
                                              m.source, m.sim_time_s, m.goal_grasped ? "  goal grasped" : "",
                                              m.violation.empty() ? "" : "  violation: " + m.violation);
      display_.show(*world_, m.state_id, caption);
    } catch (const InputError& e) {
      spdlog::warn("world state {} not shown: {}", m.state_id, e.what());
    }
  }
  display_.refresh();
  return kFramePeriod;
}

}  // namespace grtc::viewer
