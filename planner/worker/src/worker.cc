#include "grtc/worker/worker.h"

#include <fmt/format.h>
#include <spdlog/spdlog.h>
#include <unistd.h>

#include <cmath>
#include <exception>

#include "grtc/common/errors.h"
#include "grtc/messaging/channels.h"
#include "grtc/messaging/convert.h"
#include "grtc_msgs/plan_progress_t.hpp"
#include "grtc_msgs/worker_heartbeat_t.hpp"

namespace grtc::worker {
namespace {

using grtc_msgs::plan_request_t;
namespace channel = msg::channel;

const char* kindName(int8_t kind) {
  switch (kind) {
    case plan_request_t::KIND_APPROACH: return "approach";
    case plan_request_t::KIND_PUSH: return "push";
    case plan_request_t::KIND_REACH: return "reach";
    default: return "?";
  }
}

const char* plannerName(int8_t planner) { return planner == plan_request_t::PLANNER_RRT ? "rrt" : "kpiece"; }

/// Failure reasons travel in a bounded string without control characters
/// (an exception's message may hold anything).
std::string bounded(const std::string& s) { return msg::sanitizedText(s, 1000); }

}  // namespace

void validate(const WorkerConfig& c) {
  requirePositive(c.heartbeat_hz, "heartbeat rate (Hz)");
  if (c.heartbeat_hz > 1000) throw InputError(fmt::format("heartbeat rate (Hz) must be at most 1000, got {}", c.heartbeat_hz));
  requirePositive(c.scene_wait_s, "scene wait (s)");
  if (c.max_scenes < 1) throw InputError("scenes kept must be at least 1");
  if (c.max_results < 1) throw InputError("results remembered must be at least 1");
}

Worker::Worker(msg::Bus& bus, std::string id, WorkerConfig config)
    : bus_(bus),
      clock_(bus.clock()),
      id_(std::move(id)),
      config_(config),
      host_(msg::hostName()),
      pid_(static_cast<int>(getpid())) {
  validate(config_);
  if (id_.empty()) throw InputError("worker id: empty");
  if (id_.size() > msg::MessageLimits::kMaxId)
    throw InputError(fmt::format("worker id: {} bytes, at most {}", id_.size(), msg::MessageLimits::kMaxId));
  subs_.push_back(bus_.subscribe<grtc_msgs::scene_t>(channel::kScene, [this](const auto& m) { onScene(m); }));
  subs_.push_back(
      bus_.subscribe<plan_request_t>(channel::kPlanRequest, [this](const auto& m) { onRequest(m, {}); }));
  subs_.push_back(bus_.subscribe<grtc_msgs::margined_plan_request_t>(
      channel::kPlanRequestMargined, [this](const auto& m) { onRequest(m.request, msg::marginsOf(m)); }));
  subs_.push_back(
      bus_.subscribe<grtc_msgs::plan_cancel_t>(channel::kPlanCancel, [this](const auto& m) { onCancel(m); }));
}

Worker::~Worker() {
  subs_.clear();  // nothing more is delivered to this worker
  shutdown();
}

bool Worker::busy() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return phase_ != Phase::kIdle;
}

std::string Worker::currentRequest() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return phase_ == Phase::kIdle ? std::string() : current_.request_id;
}

long long Worker::requestsDone() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return requests_done_;
}

size_t Worker::scenesLoaded() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return scenes_.size();
}

Clock::duration Worker::step() {
  tick();
  std::lock_guard<std::mutex> lock(mutex_);
  return std::max(Clock::duration::zero(), next_heartbeat_ - clock_.now());
}

bool Worker::finished() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return stopped_;
}

void Worker::tick() {
  std::lock_guard<std::mutex> lock(mutex_);
  if (stopped_) return;
  reapLocked();
  if (phase_ == Phase::kWaitingForScene && secondsSince(clock_, current_since_) >= config_.scene_wait_s) {
    spdlog::warn("{}: request {} names scene {}, not received within {:.1f} s", id_, current_.request_id,
                 current_.scene_id, config_.scene_wait_s);
    planner::PlanResult r;
    r.failure_reason = "unknown_scene";
    const plan_request_t req = current_;
    answerLocked(req, r, /*remember=*/false);
    becomeIdleLocked();
  }
  if (clock_.now() >= next_heartbeat_) heartbeatLocked();
}

void Worker::shutdown() {
  {
    std::lock_guard<std::mutex> lock(mutex_);
    if (stopped_) return;
    stopped_ = true;
    cancel_ = true;
    if (phase_ == Phase::kWaitingForScene) {
      planner::PlanResult r;
      r.failure_reason = "cancelled";
      const plan_request_t req = current_;
      answerLocked(req, r, /*remember=*/true);
      becomeIdleLocked();
    } else if (phase_ == Phase::kPlanning) {
      spdlog::info("{}: shutting down, cancelling {}", id_, current_.request_id);
    }
  }
  // The planning thread takes the lock once more to publish its result.
  if (thread_.joinable()) thread_.join();
}

// ---------------------------------------------------------------- handlers

void Worker::onScene(const grtc_msgs::scene_t& m) {
  {
    std::lock_guard<std::mutex> lock(mutex_);
    for (auto it = scenes_.begin(); it != scenes_.end(); ++it)
      if (it->first == m.scene_id) {
        if (it != scenes_.begin()) {
          auto entry = std::move(*it);
          scenes_.erase(it);
          scenes_.push_front(std::move(entry));
        }
        return;
      }
  }
  // A refused scene is logged once: grtc-sim repeats its scene every 2 s.
  const std::string actual = msg::sceneIdOf(m.mjcf);
  const std::string key = m.scene_id + '/' + actual;
  for (const auto& bad : bad_scenes_)
    if (bad == key) return;
  auto refuse = [&](const std::string& why) {
    spdlog::warn("{}: scene {} ('{}') dropped: {}", id_, m.scene_id, m.name, why);
    bad_scenes_.push_back(key);
    if (bad_scenes_.size() > 16) bad_scenes_.pop_front();
  };
  if (actual != m.scene_id) return refuse(fmt::format("scene_id does not match its MJCF (which has id {})", actual));
  std::shared_ptr<const sim::Scene> scene;
  try {
    // Outside the lock: only this thread changes scenes_.
    scene = sim::Scene::loadString(m.mjcf, m.name.empty() ? m.scene_id : m.name);
  } catch (const std::exception& e) {
    return refuse(fmt::format("cannot load it: {}", e.what()));
  }
  std::lock_guard<std::mutex> lock(mutex_);
  scenes_.emplace_front(m.scene_id, scene);
  while (scenes_.size() > config_.max_scenes) scenes_.pop_back();
  spdlog::info("{}: loaded scene {} ('{}', {} objects)", id_, m.scene_id, m.name, scene->objects().size());
  if (!stopped_ && phase_ == Phase::kWaitingForScene && current_.scene_id == m.scene_id) {
    const plan_request_t req = current_;
    startLocked(req, current_margins_, scene);
  }
}

void Worker::onRequest(const plan_request_t& m, const planner::ExecutionMargins& margins) {
  if (m.worker_id != id_) return;  // every worker hears every request
  std::lock_guard<std::mutex> lock(mutex_);
  if (stopped_) return;
  if (const grtc_msgs::plan_result_t* done = rememberedLocked(m.session_id, m.request_id)) {
    grtc_msgs::plan_result_t again = *done;
    bus_.publish(channel::kPlanResult, again);
    spdlog::info("{}: request {} was answered already ({}): result published again", id_, m.request_id,
                 again.success ? "success" : again.failure_reason);
    return;
  }
  if (phase_ != Phase::kIdle) {
    if (current_.request_id == m.request_id && current_.session_id == m.session_id)
      spdlog::debug("{}: request {} again while {} it: ignored", id_, m.request_id,
                    phase_ == Phase::kPlanning ? "planning" : "holding");
    else
      spdlog::warn("{}: busy with {}, ignoring request {} (session {})", id_, current_.request_id, m.request_id,
                   m.session_id);
    return;
  }
  std::shared_ptr<const sim::Scene> scene = sceneLocked(m.scene_id);
  if (!scene) {
    spdlog::info("{}: request {} names scene {}, not loaded yet: waiting up to {:.1f} s for it", id_, m.request_id,
                 m.scene_id, config_.scene_wait_s);
    phase_ = Phase::kWaitingForScene;
    current_ = m;
    current_margins_ = margins;
    current_since_ = clock_.now();
    heartbeatLocked();
    return;
  }
  startLocked(m, margins, std::move(scene));
}

void Worker::onCancel(const grtc_msgs::plan_cancel_t& m) {
  if (!m.worker_id.empty() && m.worker_id != id_) return;
  std::lock_guard<std::mutex> lock(mutex_);
  if (phase_ == Phase::kIdle || current_.request_id != m.request_id) return;
  if (phase_ == Phase::kPlanning) {
    if (!cancel_.exchange(true))
      spdlog::info("{}: cancelling {} ({})", id_, m.request_id, m.reason.empty() ? "no reason given" : m.reason);
    return;
  }
  // Held for its scene: answered here, there is no planning to stop.
  planner::PlanResult r;
  r.failure_reason = "cancelled";
  const plan_request_t req = current_;
  answerLocked(req, r, /*remember=*/true);
  becomeIdleLocked();
}

// ---------------------------------------------------------------- planning

std::shared_ptr<const sim::Scene> Worker::sceneLocked(const std::string& scene_id) {
  for (const auto& [id, scene] : scenes_)
    if (id == scene_id) return scene;
  return nullptr;
}

void Worker::startLocked(const plan_request_t& req, const planner::ExecutionMargins& margins,
                         std::shared_ptr<const sim::Scene> scene) {
  planner::Subproblem sub;
  try {
    sub = msg::subproblemOf(req, *scene);
    planner::applyMargins(margins, sub);
  } catch (const InputError& e) {
    planner::PlanResult r;
    r.failure_reason = bounded(std::string("bad_request: ") + e.what());
    answerLocked(req, r, /*remember=*/true);
    if (phase_ != Phase::kIdle) becomeIdleLocked();
    return;
  }
  // Not planning, so a previous thread has published its result and only
  // has to return.
  if (thread_.joinable()) thread_.join();
  cancel_ = false;
  phase_ = Phase::kPlanning;
  current_ = req;
  current_margins_ = margins;
  current_since_ = clock_.now();
  spdlog::info("{}: started {} ({}, {}, seed {}, limit {:g} s, session {}{})", id_, req.request_id, kindName(req.kind),
               plannerName(req.planner), req.seed, req.time_limit_s, req.session_id,
               margins.any() ? ", margins: " + planner::describe(margins) : "");
  thread_ = std::thread(&Worker::plan, this, req, std::move(sub), std::move(scene));
  heartbeatLocked();
}

void Worker::plan(plan_request_t req, planner::Subproblem sub, std::shared_ptr<const sim::Scene> scene) {
  const Clock::time_point t0 = clock_.now();
  sub.config.on_progress = [&](const planner::PlanningProgress& p) {
    grtc_msgs::plan_progress_t m;
    m.session_id = req.session_id;
    m.request_id = req.request_id;
    m.worker_id = id_;
    m.elapsed_s = secondsSince(clock_, t0);
    m.budget_s = p.budget_s;
    m.propagations = p.propagations;
    m.tree_motions = p.tree_motions;
    bus_.publish(channel::kPlanProgress, m);
  };
  sub.config.should_stop = [this] { return cancel_.load(); };
  planner::PlanResult r;
  try {
    r = planner::solveSubproblem(scene, sub);
  } catch (const InputError& e) {
    r = {};
    r.failure_reason = bounded(std::string("bad_request: ") + e.what());
  } catch (const std::exception& e) {
    spdlog::error("{}: planning {} failed: {}", id_, req.request_id, e.what());
    r = {};
    r.failure_reason = bounded(std::string("internal_error: ") + e.what());
  }
  if (!std::isfinite(r.planning_time_s) || r.planning_time_s < 0) r.planning_time_s = secondsSince(clock_, t0);
  std::lock_guard<std::mutex> lock(mutex_);
  answerLocked(req, r, /*remember=*/true);
  becomeIdleLocked();
  // Nothing after this takes the lock: startLocked() and tick() join this
  // thread while holding it.
}

void Worker::answerLocked(const plan_request_t& req, const planner::PlanResult& r, bool remember) {
  grtc_msgs::plan_result_t m = msg::resultMessageFor(r, req, id_);
  bus_.publish(channel::kPlanResult, m);
  ++requests_done_;
  if (remember) {
    results_.push_back(m);
    while (results_.size() > config_.max_results) results_.pop_front();
  }
  const std::string outcome =
      r.success ? fmt::format("success, {} controls{}", r.plan.controls.size(), r.direct ? ", direct" : "")
                : r.failure_reason;
  spdlog::info("{}: finished {} ({}, {}, seed {}): {} in {:.2f} s", id_, req.request_id, kindName(req.kind),
               plannerName(req.planner), req.seed, outcome, r.planning_time_s);
}

void Worker::becomeIdleLocked() {
  phase_ = Phase::kIdle;
  current_ = plan_request_t();
  current_margins_ = {};
  heartbeatLocked();
}

void Worker::heartbeatLocked() {
  grtc_msgs::worker_heartbeat_t m;
  m.worker_id = id_;
  m.host = host_.substr(0, msg::MessageLimits::kMaxId);
  m.pid = pid_;
  m.busy = phase_ != Phase::kIdle;
  m.request_id = m.busy ? current_.request_id : "";
  m.session_id = m.busy ? current_.session_id : "";
  m.requests_done = requests_done_;
  m.bad_messages = bus_.badMessages();
  bus_.publish(channel::kWorkerHeartbeat, m);
  next_heartbeat_ = clock_.now() + std::chrono::duration_cast<Clock::duration>(
                                       std::chrono::duration<double>(1.0 / config_.heartbeat_hz));
}

const grtc_msgs::plan_result_t* Worker::rememberedLocked(const std::string& session_id,
                                                         const std::string& request_id) const {
  for (auto it = results_.rbegin(); it != results_.rend(); ++it)
    if (it->request_id == request_id && it->session_id == session_id) return &*it;
  return nullptr;
}

void Worker::reapLocked() {
  if (phase_ != Phase::kPlanning && thread_.joinable()) thread_.join();
}

}  // namespace grtc::worker
