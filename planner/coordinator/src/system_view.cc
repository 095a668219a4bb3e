#include "grtc/coordinator/system_view.h"

#include <fmt/format.h>
#include <spdlog/spdlog.h>

#include "grtc/common/errors.h"
#include "grtc/messaging/convert.h"

namespace grtc::coordinator {

namespace {
constexpr double kBridgeTimeoutS = 2.0;
}  // namespace

SystemView::SystemView(ExecutorKind executor, std::string session_id, bool verbose)
    : executor_(executor), session_id_(std::move(session_id)), verbose_(verbose) {}

void SystemView::onScene(const grtc_msgs::scene_t& m) {
  {
    std::lock_guard<std::mutex> lock(mutex_);
    if (m.scene_id == scene_id_) return;
    if (kept_) {
      spdlog::warn("{}: the state server now has scene {} ({}); this session keeps {}", session_id_, m.name,
                   m.scene_id, scene_id_);
      return;
    }
  }
  if (msg::sceneIdOf(m.mjcf) != m.scene_id) throw InputError("scene_id does not match the MJCF text");
  auto loaded = sim::Scene::loadString(m.mjcf, m.name);  // outside the lock: it takes a while
  std::lock_guard<std::mutex> lock(mutex_);
  scene_ = std::move(loaded);
  scene_id_ = m.scene_id;
  scene_name_ = m.name;
  world_.reset();
  if (verbose_) spdlog::info("scene {} ({}) from {}", m.name, m.scene_id, m.header.sender_id);
}

void SystemView::onWorldState(const grtc_msgs::world_state_t& m) {
  std::lock_guard<std::mutex> lock(mutex_);
  if (m.scene_id != scene_id_ || !scene_) return;
  if (m.snapshot_size != scene_->snapshotSize()) throw InputError("world state snapshot does not fit the scene");
  if (world_ && m.header.sender_id == world_->header.sender_id && m.state_id < world_->state_id) return;
  world_ = m;
}

void SystemView::onBridgeStatus(Clock::time_point now) {
  std::lock_guard<std::mutex> lock(mutex_);
  bridge_seen_ = now;
}

void SystemView::keepScene() {
  std::lock_guard<std::mutex> lock(mutex_);
  kept_ = true;
}

std::shared_ptr<const sim::Scene> SystemView::scene() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return scene_;
}

std::string SystemView::sceneId() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return scene_id_;
}

std::string SystemView::sceneName() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return scene_name_;
}

std::optional<WorldAt> SystemView::world() const {
  std::lock_guard<std::mutex> lock(mutex_);
  if (!world_) return std::nullopt;
  return WorldAt{world_->state_id, sim::Snapshot(world_->snapshot.begin(), world_->snapshot.end())};
}

int64_t SystemView::stateIdOf(const sim::Snapshot& state) const {
  std::lock_guard<std::mutex> lock(mutex_);
  if (world_ && sim::Snapshot(world_->snapshot.begin(), world_->snapshot.end()) == state) return world_->state_id;
  return 0;
}

bool SystemView::bridgeAliveLocked(Clock::time_point now) const {
  return bridge_seen_ && secondsBetween(*bridge_seen_, now) < kBridgeTimeoutS;
}

bool SystemView::bridgeAlive(Clock::time_point now) const {
  std::lock_guard<std::mutex> lock(mutex_);
  return bridgeAliveLocked(now);
}

bool SystemView::startStateReady(Clock::time_point now) const {
  std::lock_guard<std::mutex> lock(mutex_);
  if (!world_) return false;
  return executor_ != ExecutorKind::kBridge || (world_->source == "observed" && bridgeAliveLocked(now));
}

}  // namespace grtc::coordinator
