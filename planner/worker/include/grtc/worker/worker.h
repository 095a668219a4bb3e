// grtc-worker's core: plans the subproblems addressed to it, one at a time,
// with exactly the planning core's solveSubproblem(), so a worker's plan is
// the in-process plan for the same seed (docs/worker.md).
//
// On the bus: reads GRTC_SCENE, GRTC_PLAN_REQUEST, GRTC_PLAN_CANCEL; writes
// GRTC_PLAN_PROGRESS, GRTC_PLAN_RESULT, GRTC_WORKER_HEARTBEAT.
//
// Request semantics (LCM may lose, duplicate or delay anything):
//  - only requests whose worker_id is this worker's id are considered;
//  - a request (session_id, request_id) that was answered (one of the last
//    `max_results`) gets its result published again, so a resend after a
//    lost result is idempotent;
//  - the request being planned (or held) sent again: ignored (the busy
//    heartbeat acknowledges it); another request while busy: ignored, logged;
//  - a request for a scene not loaded yet is held until that scene arrives,
//    or answered "unknown_scene" after `scene_wait_s` (not remembered: a
//    resend once the scene is there is planned);
//  - a request that does not fit its scene: "bad_request: <why>".
//
// Threads: the owner calls bus.handle() and tick() from one thread (the
// handlers run there); planning runs in a thread of the worker's own and
// publishes progress, the result and the idle heartbeat from it (Bus::publish
// is thread-safe). The Bus must outlive the Worker.
#pragma once

#include <atomic>
#include <chrono>
#include <cstdint>
#include <deque>
#include <memory>
#include <mutex>
#include <string>
#include <thread>
#include <utility>

#include "grtc/messaging/bus.h"
#include "grtc/messaging/convert.h"
#include "grtc/messaging/node_loop.h"
#include "grtc/planner/subproblem.h"
#include "grtc/sim/scene.h"
#include "grtc_msgs/plan_cancel_t.hpp"
#include "grtc_msgs/plan_request_t.hpp"
#include "grtc_msgs/plan_result_t.hpp"
#include "grtc_msgs/scene_t.hpp"

namespace grtc::worker {

struct WorkerConfig {
  double heartbeat_hz = 4.0;   ///< heartbeats from tick(); also one on every busy/idle change
  double scene_wait_s = 10.0;  ///< how long a request waits for its scene (a lossy network loses some copies)
  size_t max_scenes = 4;       ///< loaded scenes kept (most recently used)
  size_t max_results = 64;     ///< answered requests remembered for re-publishing
};

/// Throws InputError naming the field.
void validate(const WorkerConfig& config);

class Worker : public msg::Node {
 public:
  /// Subscribes on `bus`; `id` is the worker_id it answers to (non-empty).
  /// Time (heartbeats, the scene wait, reported elapsed times) is the bus's
  /// clock; the planner's own budgets run on real time.
  Worker(msg::Bus& bus, std::string id, WorkerConfig config = {});
  /// shutdown().
  ~Worker();
  Worker(const Worker&) = delete;
  Worker& operator=(const Worker&) = delete;

  /// Heartbeats at the configured rate, the held request's scene time-out,
  /// reaping a finished planning thread. Call after each bus.handle().
  void tick();
  /// msg::Node: tick(), and the time until the next heartbeat.
  Clock::duration step() override;
  /// msg::Node: shutdown().
  void requestStop() override { shutdown(); }
  bool finished() const override;
  /// Cancels the current plan (its "cancelled" result is published) and
  /// joins the planning thread. Idempotent; requests after it are ignored.
  void shutdown();

  const std::string& id() const { return id_; }
  bool busy() const;
  /// The request being planned or held ("" when idle).
  std::string currentRequest() const;
  long long requestsDone() const;
  size_t scenesLoaded() const;

 private:
  enum class Phase { kIdle, kWaitingForScene, kPlanning };

  void onScene(const grtc_msgs::scene_t& m);
  void onRequest(const grtc_msgs::plan_request_t& m, const planner::ExecutionMargins& margins);
  void onCancel(const grtc_msgs::plan_cancel_t& m);

  // All *Locked functions need mutex_ held.
  std::shared_ptr<const sim::Scene> sceneLocked(const std::string& scene_id);
  void startLocked(const grtc_msgs::plan_request_t& req, const planner::ExecutionMargins& margins,
                   std::shared_ptr<const sim::Scene> scene);
  void plan(grtc_msgs::plan_request_t req, planner::Subproblem sub, std::shared_ptr<const sim::Scene> scene);
  /// Publishes a result for `req` (remembered unless `remember` is false),
  /// counts it, logs it.
  void answerLocked(const grtc_msgs::plan_request_t& req, const planner::PlanResult& r, bool remember);
  void becomeIdleLocked();
  void heartbeatLocked();
  const grtc_msgs::plan_result_t* rememberedLocked(const std::string& session_id, const std::string& request_id) const;
  void reapLocked();

  msg::Bus& bus_;
  const Clock& clock_;
  const std::string id_;
  const WorkerConfig config_;
  const std::string host_;
  const int pid_;

  mutable std::mutex mutex_;
  Phase phase_ = Phase::kIdle;
  grtc_msgs::plan_request_t current_;   ///< valid unless idle
  planner::ExecutionMargins current_margins_;    ///< of current_ (zero: it came as a plain plan_request_t)
  Clock::time_point current_since_;     ///< when it was received (waiting) or started (planning)
  std::atomic<bool> cancel_{false};
  std::thread thread_;
  bool stopped_ = false;
  long long requests_done_ = 0;
  Clock::time_point next_heartbeat_;
  std::deque<std::pair<std::string, std::shared_ptr<const sim::Scene>>> scenes_;  ///< most recent first
  std::deque<std::string> bad_scenes_;  ///< ids refused once (logged once)
  std::deque<grtc_msgs::plan_result_t> results_;  ///< newest last
  std::vector<msg::Subscription> subs_;  ///< last: ends before the rest of the worker
};

}  // namespace grtc::worker
