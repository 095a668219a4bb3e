#include "grtc/coordinator/coordinator.h"

#include <fmt/format.h>
#include <spdlog/spdlog.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <condition_variable>
#include <deque>
#include <map>
#include <mutex>
#include <optional>
#include <set>
#include <thread>

#include "grtc/common/errors.h"
#include "grtc/messaging/channels.h"
#include "grtc/messaging/convert.h"
#include "grtc/messaging/session_log.h"
#include "grtc/planner/action_source_factory.h"
#include "grtc/planner/background_reach.h"
#include "grtc_msgs/bridge_status_t.hpp"

namespace grtc::coordinator {

namespace ch = msg::channel;
using Clock = std::chrono::steady_clock;
using grtc_msgs::exec_status_t;

namespace {

double secondsSince(Clock::time_point t) { return std::chrono::duration<double>(Clock::now() - t).count(); }

std::string generatedSessionId() {
  const auto now = std::chrono::system_clock::now();
  const std::time_t t = std::chrono::system_clock::to_time_t(now);
  std::tm tm{};
  gmtime_r(&t, &tm);
  char buf[32];
  std::strftime(buf, sizeof buf, "%Y%m%d-%H%M%S", &tm);
  return fmt::format("s{}-{}", buf, getpid());
}

struct WorkerInfo {
  Clock::time_point last_seen;
  bool busy = false;
  std::string request_id, session_id;
  std::string host;
  int pid = 0;
};

}  // namespace

void validate(const CoordinatorConfig& c) {
  if (c.race < 1 || c.race > 16) throw InputError(fmt::format("race must be 1..16 workers, got {}", c.race));
  if (c.min_workers < 1) throw InputError(fmt::format("min workers must be at least 1, got {}", c.min_workers));
  requirePositive(c.worker_timeout_s, "worker timeout");
  requirePositive(c.resend_after_s, "resend interval");
  requirePositive(c.system_wait_s, "system wait");
  if (c.executor != "sim" && c.executor != "bridge")
    throw InputError(fmt::format("--executor: '{}' is neither 'sim' nor 'bridge'", c.executor));
  requirePositive(c.status_rate_hz, "status rate");
  planner::validate(sessionConfig(c));
}

planner::GuidedConfig sessionConfig(const CoordinatorConfig& c) {
  planner::GuidedConfig s = c.session;
  if (c.reach_probe_s)
    s.reach_probe_s = *c.reach_probe_s;
  else if (c.source == "console" || c.source == "none")
    s.reach_probe_s = 0;
  return s;
}

// Everything the LCM handlers learn, shared with the session thread.
struct Coordinator::Impl {
  Impl(msg::Bus& b, CoordinatorConfig c) : bus(b), config(std::move(c)) {}

  msg::Bus& bus;
  CoordinatorConfig config;
  std::string session_id;
  std::unique_ptr<msg::SessionLog> log;
  Clock::time_point created = Clock::now();

  mutable std::mutex mutex;
  std::condition_variable changed;
  std::mutex status_order;  ///< taken by publishStatus() only, never while holding `mutex`

  // From the state server.
  std::shared_ptr<const sim::Scene> scene;
  std::string scene_id, scene_name;
  std::optional<grtc_msgs::world_state_t> world;
  // From workers.
  std::map<std::string, WorkerInfo> workers;
  std::set<std::string> assigned;  ///< workers with one of our requests in flight
  std::map<std::string, grtc_msgs::plan_result_t> results;
  std::map<std::string, grtc_msgs::plan_progress_t> progress;
  std::set<std::string> foreign_cancelled;  ///< other sessions' requests we cancelled
  // From whoever executes.
  std::map<std::string, exec_status_t> exec_status;
  std::optional<Clock::time_point> bridge_seen;  ///< last GRTC_BRIDGE_STATUS
  // From the console.
  std::deque<planner::HighLevelAction> console_actions;
  std::map<std::string, int64_t> console_action_ids;  ///< sender -> last action_id

  // Session.
  std::atomic<bool> stop_requested{false};
  bool cancel_action = false;  ///< the operator cancelled the subproblem in progress
  std::atomic<bool> finished{false};
  bool started = false;
  int exit_code = kExitNoSolution;
  std::thread session_thread;
  planner::SessionResult result;
  planner::SessionProgress last_progress;
  std::string state = "waiting";
  Clock::time_point session_t0;
  sim::Snapshot session_start;
  Clock::time_point last_status;
  int request_counter = 0;
  int exec_counter = 0;
  std::vector<std::string> last_subproblem_workers;

  std::unique_ptr<planner::ActionSource> source;
  std::vector<msg::Subscription> subs;  ///< last: ends before the state it feeds

  void note(const std::string& line) {
    if (config.verbose) spdlog::info("{}", line);
  }

  bool workerAlive(const WorkerInfo& w) const { return secondsSince(w.last_seen) < config.worker_timeout_s; }

  // Free: alive, idle by its own account, and nothing of ours in flight.
  // Workers not used by the previous subproblem first (push and reach land
  // on distinct workers), then by id for a stable order.
  std::vector<std::string> freeWorkers() const {
    std::vector<std::string> out;
    for (const auto& [id, w] : workers)
      if (workerAlive(w) && !w.busy && !assigned.count(id)) out.push_back(id);
    std::stable_partition(out.begin(), out.end(), [&](const std::string& id) {
      return std::find(last_subproblem_workers.begin(), last_subproblem_workers.end(), id) ==
             last_subproblem_workers.end();
    });
    return out;
  }

  int aliveWorkers() const {
    int n = 0;
    for (const auto& [id, w] : workers) n += workerAlive(w) ? 1 : 0;
    return n;
  }

  void cancel(const std::string& request_id, const std::string& worker_id, const std::string& reason) {
    grtc_msgs::plan_cancel_t c;
    c.session_id = session_id;
    c.request_id = request_id;
    c.worker_id = worker_id;
    c.reason = reason;
    bus.publish(ch::kPlanCancel, c);
  }

  // ---- handlers (LCM thread) ----

  void onScene(const grtc_msgs::scene_t& m) {
    {
      std::lock_guard<std::mutex> lock(mutex);
      if (m.scene_id == scene_id) return;
      if (started) {
        spdlog::warn("{}: the state server now has scene {} ({}); this session keeps {}", session_id, m.name,
                     m.scene_id, scene_id);
        return;
      }
    }
    if (msg::sceneIdOf(m.mjcf) != m.scene_id) throw InputError("scene_id does not match the MJCF text");
    auto loaded = sim::Scene::loadString(m.mjcf, m.name);  // InputError: counted as rejected by the bus
    std::lock_guard<std::mutex> lock(mutex);
    scene = std::move(loaded);
    scene_id = m.scene_id;
    scene_name = m.name;
    world.reset();
    note(fmt::format("scene {} ({}) from {}", m.name, m.scene_id, m.header.sender_id));
    changed.notify_all();
  }

  void onWorldState(const grtc_msgs::world_state_t& m) {
    std::lock_guard<std::mutex> lock(mutex);
    if (m.scene_id != scene_id || !scene) return;
    if (m.snapshot_size != scene->snapshotSize()) throw InputError("world state snapshot does not fit the scene");
    if (world && m.header.sender_id == world->header.sender_id && m.state_id < world->state_id) return;
    world = m;
    changed.notify_all();
  }

  void onHeartbeat(const grtc_msgs::worker_heartbeat_t& m) {
    std::lock_guard<std::mutex> lock(mutex);
    const bool is_new = !workers.count(m.worker_id) || !workerAlive(workers[m.worker_id]);
    WorkerInfo& w = workers[m.worker_id];
    w.last_seen = Clock::now();
    w.busy = m.busy;
    w.request_id = m.request_id;
    w.session_id = m.session_id;
    w.host = m.host;
    w.pid = m.pid;
    if (is_new) note(fmt::format("worker {} (host {}, pid {}) is up", m.worker_id, m.host, m.pid));
    // One coordinator per bus: work left over from an earlier session (a
    // restarted coordinator) is cancelled so the worker is free again.
    if (started && m.busy && m.session_id != session_id && !foreign_cancelled.count(m.request_id)) {
      foreign_cancelled.insert(m.request_id);
      note(fmt::format("cancelling {} on {}: left over from session {}", m.request_id, m.worker_id, m.session_id));
      cancel(m.request_id, m.worker_id, "superseded by session " + session_id);
    }
    changed.notify_all();
  }

  void onResult(const grtc_msgs::plan_result_t& m) {
    if (m.session_id != session_id) return;
    std::lock_guard<std::mutex> lock(mutex);
    results.emplace(m.request_id, m);  // the first copy wins; re-sends are the same
    changed.notify_all();
  }

  void onProgress(const grtc_msgs::plan_progress_t& m) {
    if (m.session_id != session_id) return;
    std::lock_guard<std::mutex> lock(mutex);
    progress[m.request_id] = m;
    changed.notify_all();
  }

  void onBridgeStatus(const grtc_msgs::bridge_status_t&) {
    std::lock_guard<std::mutex> lock(mutex);
    bridge_seen = Clock::now();
    changed.notify_all();
  }

  bool bridgeAlive() const { return bridge_seen && secondsSince(*bridge_seen) < 2.0; }

  /// With a robot bridge the session starts from the start state it observed.
  bool startStateReady() const {
    if (!world) return false;
    return config.executor != "bridge" || (world->source == "observed" && bridgeAlive());
  }

  void onExecStatus(const exec_status_t& m) {
    if (m.session_id != session_id) return;
    std::lock_guard<std::mutex> lock(mutex);
    exec_status[m.exec_id] = m;
    changed.notify_all();
  }

  // The operator's cancel (request_id "*" for this session): the subproblem
  // being planned stops, the action fails as "cancelled", the next is asked for.
  void onCancel(const grtc_msgs::plan_cancel_t& m) {
    if (m.header.sender_id == bus.senderId() || m.request_id != "*" || m.session_id != session_id) return;
    std::lock_guard<std::mutex> lock(mutex);
    cancel_action = true;
    note(fmt::format("cancel from {}: {}", m.header.sender_id, m.reason));
    changed.notify_all();
  }

  void onAction(const grtc_msgs::action_t& m) {
    if (!m.session_id.empty() && m.session_id != session_id) return;
    std::lock_guard<std::mutex> lock(mutex);
    int64_t& last = console_action_ids[m.header.sender_id];
    if (m.action_id <= last) return;  // a re-send of an action already taken
    last = m.action_id;
    console_actions.push_back(m.kind == grtc_msgs::action_t::KIND_REACH
                                  ? planner::HighLevelAction::reach()
                                  : planner::HighLevelAction::push(m.object, m.target_x, m.target_y));
    changed.notify_all();
  }

  // ---- status (any thread) ----

  void publishStatus() {
    // Built and published under one lock: a periodic status built before the
    // final one cannot be published after it (the last status is the outcome).
    std::lock_guard<std::mutex> order(status_order);
    grtc_msgs::session_status_t s;
    {
      std::lock_guard<std::mutex> lock(mutex);
      s.session_id = session_id;
      s.scene_id = scene_id;
      s.state = state;
      s.source = config.source;
      const planner::SessionProgress& p = last_progress;
      s.action_index = p.action_index;
      s.action = p.action;
      s.phase_elapsed_s = std::max(0.0, p.phase_elapsed_s);
      s.phase_budget_s = std::max(0.0, p.phase_budget_s);
      s.session_elapsed_s = started ? secondsSince(session_t0) : 0.0;
      s.session_budget_s = config.session.overall_time_s;
      s.proposed_actions = finished ? result.proposed_actions : p.proposed_actions;
      s.successful_actions = finished ? result.successful_actions : p.successful_actions;
      s.guidance_time_s = finished ? result.guidance_time_s : p.guidance_time_s;
      if (finished) s.session_elapsed_s = result.total_time_s;
      s.failure_reason = finished ? result.failure_reason : "";
      s.log_path = log ? log->path() : "";
      for (const auto& [id, w] : workers)
        if (workerAlive(w) && w.busy && w.session_id == session_id &&
            static_cast<int>(s.active_requests.size()) < msg::MessageLimits::kMaxActive) {
          s.active_requests.push_back(w.request_id);
          s.active_workers.push_back(id);
        }
      s.num_active = static_cast<int32_t>(s.active_requests.size());
      last_status = Clock::now();
    }
    bus.publish(ch::kSessionStatus, s);
  }
};

namespace {

// ---- the coordinator's own check of every plan ----

// Re-simulates each accepted worker plan here, in a thread of its own, while
// the session goes on from the end state the worker reported; execution
// waits for it, so no plan runs before it has re-simulated here to the very
// state the worker reported.
class Verifier {
 public:
  explicit Verifier(std::shared_ptr<const sim::Scene> scene) : world_(std::move(scene)), thread_([this] { loop(); }) {}
  ~Verifier() {
    {
      std::lock_guard<std::mutex> lock(mutex_);
      stop_ = true;
    }
    cv_.notify_all();
    thread_.join();
  }

  void submit(std::string label, sim::Snapshot start, planner::Plan plan, planner::WorldGoalTest goal,
              sim::Snapshot expected, sim::ValidityLimits limits) {
    std::lock_guard<std::mutex> lock(mutex_);
    jobs_.push_back(
        {std::move(label), std::move(start), std::move(plan), std::move(goal), std::move(expected), limits});
    cv_.notify_all();
  }

  /// Waits for everything submitted: "" if all passed, else the first failure
  /// since the last call ("<request>: <why>").
  std::string waitAll() {
    std::unique_lock<std::mutex> lock(mutex_);
    cv_.wait(lock, [this] { return jobs_.empty() && !busy_; });
    std::string out;
    std::swap(out, failure_);
    return out;
  }

 private:
  struct Job {
    std::string label;
    sim::Snapshot start;
    planner::Plan plan;
    planner::WorldGoalTest goal;
    sim::Snapshot expected;
    sim::ValidityLimits limits;  ///< the rules the subproblem was planned under
  };

  void loop() {
    std::unique_lock<std::mutex> lock(mutex_);
    for (;;) {
      cv_.wait(lock, [this] { return stop_ || !jobs_.empty(); });
      if (stop_) return;
      Job job = std::move(jobs_.front());
      jobs_.pop_front();
      busy_ = true;
      lock.unlock();
      world_.setLimits(job.limits);
      const planner::Resimulation r = planner::resimulate(world_, job.start, job.plan, job.goal);
      std::string why;
      if (!r.valid) why = fmt::format("{}", sim::violationName(r.violation));
      else if (!r.goal_reached) why = "goal_not_reached";
      else if (r.final_state != job.expected) why = "end_state_differs_from_worker";
      lock.lock();
      busy_ = false;
      if (!why.empty() && failure_.empty()) failure_ = job.label + ": " + why;
      if (!why.empty()) spdlog::warn("re-simulation of {} failed here: {}", job.label, why);
      cv_.notify_all();
    }
  }

  sim::World world_;
  std::mutex mutex_;
  std::condition_variable cv_;
  std::deque<Job> jobs_;
  bool busy_ = false, stop_ = false;
  std::string failure_;
  std::thread thread_;
};

// ---- subproblems on workers ----

class RemoteSolver : public planner::SubproblemSolver {
 public:
  /// `beside`: the solver of the reach planned beside the actions; the
  /// operator's cancel and the push/reach worker alternation are not its.
  RemoteSolver(Coordinator::Impl& c, Verifier& verifier, bool beside = false)
      : c_(c), verifier_(verifier), beside_(beside) {}

  planner::PlanResult solve(const planner::Subproblem& sub) override {
    const Clock::time_point t0 = Clock::now();
    std::shared_ptr<const sim::Scene> scene;
    std::string scene_id;
    int64_t start_state_id = 0;
    {
      std::lock_guard<std::mutex> lock(c_.mutex);
      scene = c_.scene;
      scene_id = c_.scene_id;
      if (c_.world && sim::Snapshot(c_.world->snapshot.begin(), c_.world->snapshot.end()) == sub.start)
        start_state_id = c_.world->state_id;
    }
    const std::optional<planner::GoalSpec> goal = planner::goalFor(scene, sub);
    if (!goal) {
      planner::PlanResult none;
      none.failure_reason = "no_approach_state";
      return none;
    }
    // Seeds: the first attempt uses the subproblem's own seed, so one worker
    // finds exactly the plan the in-process session would.
    std::deque<unsigned> seeds;
    const int race = beside_ ? 1 : c_.config.race;  // beside the actions: one worker, the others plan them
    for (int k = 0; k < race; ++k) seeds.push_back(sub.config.seed + static_cast<unsigned>(k) * 1000003u);
    const double budget = sub.config.time_limit_s;
    const double grace = 3.0;  // messaging and a worker's last propagation after its time limit

    std::vector<Attempt> attempts;
    std::vector<std::string> used;
    std::string last_failure;
    planner::PlanResult out;
    std::unique_lock<std::mutex> lock(c_.mutex);
    if (!beside_) c_.cancel_action = false;  // a cancel sent before this subproblem is not for it
    for (;;) {
      if (c_.stop_requested || (!beside_ && c_.cancel_action) || (sub.config.should_stop && sub.config.should_stop()))
        return finishAll(attempts, lock, "cancelled", t0);
      // Beside the actions only while another worker is left for them.
      if (beside_ && c_.aliveWorkers() < 2) return finishAll(attempts, lock, "no_spare_worker", t0);
      const double elapsed = secondsSince(t0);
      if (elapsed > budget + grace) return finishAll(attempts, lock, last_failure.empty() ? "timeout" : last_failure, t0);

      // Results of our attempts.
      for (Attempt& a : attempts) {
        if (a.done) continue;
        const auto it = c_.results.find(a.request.request_id);
        if (it == c_.results.end()) continue;
        a.done = true;
        c_.assigned.erase(a.worker);
        const grtc_msgs::plan_result_t& r = it->second;
        c_.note(fmt::format("{} <- {}: {} in {:.2f} s ({} controls{})", a.request.request_id, a.worker,
                            r.success ? "plan" : "no plan: " + r.failure_reason, r.planning_time_s, r.num_controls,
                            r.direct ? ", straight path" : ""));
        if (!r.success) {
          last_failure = r.failure_reason;
          continue;
        }
        // Never trust a plan blindly: it is re-simulated here (Verifier)
        // before anything executes it; meanwhile the session goes on from
        // the end state the worker reports.
        const planner::Plan plan = msg::takePlan(r);
        sim::Snapshot reported(r.final_state.begin(), r.final_state.end());
        if (reported.size() != sub.start.size()) {
          last_failure = "bad_result:final_state_size";
          continue;
        }
        verifier_.submit(a.request.request_id, sub.start, plan, goal->reached, reported, sub.config.limits);
        out = msg::resultOf(r);
        out.resim.valid = out.resim.goal_reached = true;
        out.resim.final_state = std::move(reported);
        out.success = true;
        out.planning_time_s = secondsSince(t0);
        if (!beside_) c_.last_subproblem_workers = used;
        for (Attempt& other : attempts)
          if (!other.done) {
            other.done = true;
            c_.assigned.erase(other.worker);
            c_.cancel(other.request.request_id, other.worker, "race won by " + a.worker);
          }
        return out;
      }

      // Workers that went silent: their seed goes back to the queue.
      for (Attempt& a : attempts) {
        if (a.done) continue;
        const auto w = c_.workers.find(a.worker);
        if (w != c_.workers.end() && c_.workerAlive(w->second)) {
          // A request the worker never saw (lost datagram): send it again.
          const bool acknowledged = w->second.request_id == a.request.request_id;
          if (!acknowledged && secondsSince(a.last_sent) > c_.config.resend_after_s &&
              w->second.last_seen > a.last_sent) {
            a.last_sent = Clock::now();
            publishRequest(a.request, sub);
          }
          continue;
        }
        a.done = true;
        c_.assigned.erase(a.worker);
        seeds.push_front(static_cast<unsigned>(a.request.seed));
        c_.note(fmt::format("{}: worker {} stopped answering; giving the request to another worker",
                            a.request.request_id, a.worker));
      }

      // Dispatch queued seeds to free workers, with what is left of the budget.
      const double left = budget - secondsSince(t0);
      if (!seeds.empty() && left > 0.05) {
        for (const std::string& worker : c_.freeWorkers()) {
          if (seeds.empty()) break;
          Attempt a;
          a.worker = worker;
          planner::Subproblem attempt = sub;
          attempt.config.seed = seeds.front();
          attempt.config.time_limit_s = left;
          seeds.pop_front();
          const std::string id = fmt::format("{}/a{}/{}/{}", c_.session_id, sub.action_index,
                                             planner::subproblemName(sub.kind), ++c_.request_counter);
          a.request = msg::requestFor(attempt, c_.session_id, id, worker, scene_id, start_state_id);
          a.last_sent = Clock::now();
          c_.assigned.insert(worker);
          used.push_back(worker);
          c_.note(fmt::format("{} -> {} ({} seed {}, {:.1f} s{})", id, worker,
                              planner::plannerName(attempt.config.planner), attempt.config.seed, left,
                              beside_ ? ", beside the actions" : ""));
          publishRequest(a.request, sub);
          attempts.push_back(std::move(a));
        }
      }

      const bool pending = std::any_of(attempts.begin(), attempts.end(), [](const Attempt& a) { return !a.done; });
      if (!pending && seeds.empty()) return finishAll(attempts, lock, last_failure.empty() ? "timeout" : last_failure, t0);
      if (!pending && left <= 0.05) return finishAll(attempts, lock, attempts.empty() ? "no_worker" : "timeout", t0);

      // Progress of the attempt furthest along, for the session's display.
      if (sub.config.on_progress) {
        for (const Attempt& a : attempts)
          if (!a.done)
            if (const auto p = c_.progress.find(a.request.request_id); p != c_.progress.end()) {
              planner::PlanningProgress pp{secondsSince(t0), budget, p->second.propagations, p->second.tree_motions};
              lock.unlock();
              sub.config.on_progress(pp);
              lock.lock();
              break;
            }
      }
      c_.changed.wait_for(lock, std::chrono::milliseconds(100));
    }
  }

 private:
  struct Attempt {
    grtc_msgs::plan_request_t request;
    std::string worker;
    Clock::time_point last_sent;
    bool done = false;
  };

  // A subproblem with margins (plans a robot executes) travels as a
  // margined_plan_request_t; every other as the plain request.
  void publishRequest(grtc_msgs::plan_request_t& request, const planner::Subproblem& sub) {
    const planner::ExecutionMargins margins = planner::marginsOf(sub);
    if (!margins.any()) {
      c_.bus.publish(ch::kPlanRequest, request);
      return;
    }
    grtc_msgs::margined_plan_request_t m = msg::marginedRequestFor(request, margins);
    c_.bus.publish(ch::kPlanRequestMargined, m);
  }

  planner::PlanResult finishAll(std::vector<Attempt>& attempts, std::unique_lock<std::mutex>&, const std::string& why,
                                Clock::time_point t0) {
    for (Attempt& a : attempts)
      if (!a.done) {
        a.done = true;
        c_.assigned.erase(a.worker);
        c_.cancel(a.request.request_id, a.worker, why);
      }
    planner::PlanResult r;
    r.failure_reason = why;
    r.planning_time_s = secondsSince(t0);
    return r;
  }

  Coordinator::Impl& c_;
  Verifier& verifier_;
  const bool beside_;
};

// ---- execution on the state server ----

class RemoteExecutor : public planner::PlanExecutor {
 public:
  RemoteExecutor(Coordinator::Impl& c, Verifier& verifier) : c_(c), verifier_(verifier) {}

  // Pipelined: a verified plan is sent and the session goes on from the
  // predicted state while the state server runs it (its physics is the
  // planner's, so the prediction is exact); the next call, or settle(),
  // waits for it and checks the state the server reports. Nothing is sent
  // before the coordinator's own re-simulation of its plans has passed.
  planner::ExecutionOutcome execute(const sim::Snapshot& start, const planner::Plan& plan,
                                    const sim::Snapshot& predicted, const std::string& label) override {
    if (const std::string bad = verifier_.waitAll(); !bad.empty()) return {false, "coordinator_verify:" + bad, {}};
    if (pending_) {
      planner::ExecutionOutcome previous = waitFor(*pending_);
      pending_.reset();
      if (!previous.ok) return {false, "previous_execution:" + previous.reason, previous.state};
      if (previous.state != start)  // this plan was planned from a state the world is not in
        return {false, "previous_execution:deviated", previous.state};
    }
    std::unique_lock<std::mutex> lock(c_.mutex);
    if (!c_.world) return {false, "no_world_state", {}};
    if (sim::Snapshot(c_.world->snapshot.begin(), c_.world->snapshot.end()) != start)
      spdlog::warn("{}: executing '{}' from a state that differs from the server's state {}", c_.session_id, label,
                   c_.world->state_id);
    Pending p;
    p.request.session_id = c_.session_id;
    p.request.exec_id = fmt::format("{}/e{}", c_.session_id, ++c_.exec_counter);
    p.request.label = label;
    p.request.start_state_id = c_.world->state_id;
    msg::putPlan(plan, p.request);
    p.predicted = predicted;
    p.sent = p.last_sent = Clock::now();
    // Generous: the executor may pace execution in real time.
    p.timeout_s = 30.0 + 2.0 * plan.totalDuration();
    c_.note(fmt::format("{}: executing '{}' ({} controls, {:.1f} s) from state {}", p.request.exec_id, label,
                        plan.controls.size(), plan.totalDuration(), p.request.start_state_id));
    c_.bus.publish(ch::kExecRequest, p.request);
    pending_ = std::move(p);
    lock.unlock();
    if (!c_.config.pipeline_execution) return settle();
    return {true, "", predicted};
  }

  planner::ExecutionOutcome settle() override {
    if (!pending_) return {true, "", {}};
    planner::ExecutionOutcome out = waitFor(*pending_);
    pending_.reset();
    return out;
  }

 private:
  struct Pending {
    grtc_msgs::exec_request_t request{};
    sim::Snapshot predicted;
    Clock::time_point sent, last_sent;
    double timeout_s = 0;
  };

  planner::ExecutionOutcome waitFor(Pending& p) {
    std::unique_lock<std::mutex> lock(c_.mutex);
    const std::string& id = p.request.exec_id;
    for (;;) {
      if (c_.stop_requested) return {false, "cancelled", {}};
      if (secondsSince(p.sent) > p.timeout_s) return {false, "timeout", {}};
      const auto it = c_.exec_status.find(id);
      if (it == c_.exec_status.end()) {
        if (secondsSince(p.last_sent) > c_.config.resend_after_s) {
          p.last_sent = Clock::now();
          c_.bus.publish(ch::kExecRequest, p.request);  // idempotent by exec_id
        }
      } else if (it->second.state == exec_status_t::STATE_REFUSED) {
        return {false, "refused:" + it->second.reason, {}};
      } else if (it->second.state != exec_status_t::STATE_RUNNING) {
        const exec_status_t status = it->second;
        // The state it left the world in.
        while (!(c_.world && c_.world->state_id >= status.result_state_id)) {
          if (secondsSince(p.sent) > p.timeout_s) return {false, "no_state_after_execution", {}};
          c_.changed.wait_for(lock, std::chrono::milliseconds(100));
        }
        planner::ExecutionOutcome out;
        out.ok = status.state == exec_status_t::STATE_DONE;
        out.reason = status.reason;
        out.state.assign(c_.world->snapshot.begin(), c_.world->snapshot.end());
        if (out.ok && out.state != p.predicted) {
          double worst = 0;
          for (size_t i = 0; i < out.state.size() && i < p.predicted.size(); ++i)
            worst = std::max(worst, std::fabs(out.state[i] - p.predicted[i]));
          c_.note(fmt::format("{}: executed state differs from the prediction (max |diff| {:.3g})", id, worst));
        }
        c_.note(fmt::format("{}: {} -> state {}", id, out.ok ? "done" : "failed: " + out.reason, c_.world->state_id));
        return out;
      }
      c_.changed.wait_for(lock, std::chrono::milliseconds(100));
    }
  }

  Coordinator::Impl& c_;
  Verifier& verifier_;
  std::optional<Pending> pending_;
};

// ---- actions from the operator console ----

class ConsoleSource : public planner::ActionSource {
 public:
  ConsoleSource(Coordinator::Impl& c, unsigned seed)
      : c_(c), heuristic_(planner::makeActionSource("heuristic", seed)) {}

  // Mixed initiative: while the operator chooses, the heuristic's proposal
  // for the same state is published on GRTC_SUGGESTION for the console.
  std::optional<planner::HighLevelAction> next(const sim::World& world,
                                               const std::vector<planner::ActionOutcome>& history) override {
    // Actions that arrived while planning are kept, in order (the operator
    // may type ahead); each is taken once (action_id).
    suggest(world, history);
    std::unique_lock<std::mutex> lock(c_.mutex);
    while (c_.console_actions.empty()) {
      // T_overall includes the operator's time: waiting ends with it.
      if (c_.stop_requested || secondsSince(c_.session_t0) >= c_.config.session.overall_time_s) return std::nullopt;
      c_.changed.wait_for(lock, std::chrono::milliseconds(100));
    }
    planner::HighLevelAction a = c_.console_actions.front();
    c_.console_actions.pop_front();
    return a;
  }
  std::string name() const override { return "console"; }

 private:
  void suggest(const sim::World& world, const std::vector<planner::ActionOutcome>& history) {
    const std::optional<planner::HighLevelAction> a = heuristic_->next(world, history);
    if (!a) return;
    grtc_msgs::action_t m{};
    m.session_id = c_.session_id;
    m.action_id = ++suggestions_;
    m.kind = a->isReach() ? grtc_msgs::action_t::KIND_REACH : grtc_msgs::action_t::KIND_PUSH;
    m.object = a->object;
    m.target_x = a->x;
    m.target_y = a->y;
    m.guidance_s = 0;
    c_.bus.publish(ch::kSuggestion, m);
    c_.note(fmt::format("suggestion {}: {}", m.action_id, planner::describe(*a)));
  }

  Coordinator::Impl& c_;
  std::unique_ptr<planner::ActionSource> heuristic_;
  int64_t suggestions_ = 0;
};

// Publishes the outcome of each action as the session asks for the next one
// (the history then holds it), whatever the source.
class OutcomeReporter : public planner::ActionSource {
 public:
  OutcomeReporter(Coordinator::Impl& c, planner::ActionSource& inner) : c_(c), inner_(inner) {}
  std::optional<planner::HighLevelAction> next(const sim::World& world,
                                               const std::vector<planner::ActionOutcome>& history) override {
    for (; reported_ < history.size(); ++reported_) publish(history[reported_], static_cast<int>(reported_));
    return inner_.next(world, history);
  }
  /// At the session's end: the actions it did not ask past (the last push
  /// before running out of time, say) get their outcome too.
  void flush(const planner::SessionResult& r) {
    for (; reported_ < r.actions.size(); ++reported_) publish(r.actions[reported_].outcome, static_cast<int>(reported_));
  }
  std::string name() const override { return inner_.name(); }
  long long filteredProposals() const override { return inner_.filteredProposals(); }

 private:
  void publish(const planner::ActionOutcome& o, int index) {
    grtc_msgs::action_outcome_t m{};
    m.session_id = c_.session_id;
    m.action_index = index;
    m.action = planner::describe(o.action);
    m.object = o.action.object;
    m.target_x = o.action.x;
    m.target_y = o.action.y;
    m.success = o.success;
    m.failed_phase = o.failed_phase;
    m.reason = o.reason.substr(0, 1000);
    c_.bus.publish(ch::kActionOutcome, m);
  }
  Coordinator::Impl& c_;
  planner::ActionSource& inner_;
  size_t reported_ = 0;
};

}  // namespace

Coordinator::Coordinator(msg::Bus& bus, CoordinatorConfig config) : impl_(std::make_unique<Impl>(bus, std::move(config))) {
  Impl& c = *impl_;
  validate(c.config);
  if (c.config.executor == "bridge") c.config.pipeline_execution = false;  // plan from what the robot saw
  c.config.session = sessionConfig(c.config);
  c.session_id = c.config.session_id.empty() ? generatedSessionId() : c.config.session_id;
  if (c.config.source == "console")
    c.source = std::make_unique<ConsoleSource>(c, c.config.session.seed);
  else
    c.source = planner::makeActionSource(c.config.source, c.config.session.seed);
  const std::string dir = c.config.log_dir.empty() ? msg::defaultLogDir() : c.config.log_dir;
  c.log = std::make_unique<msg::SessionLog>(bus.raw(), dir + "/" + c.session_id + ".lcmlog", bus.clock());
  c.subs.push_back(bus.subscribe<grtc_msgs::scene_t>(ch::kScene, [&c](const auto& m) { c.onScene(m); }));
  c.subs.push_back(bus.subscribe<grtc_msgs::world_state_t>(ch::kWorldState, [&c](const auto& m) { c.onWorldState(m); }));
  c.subs.push_back(bus.subscribe<grtc_msgs::worker_heartbeat_t>(ch::kWorkerHeartbeat, [&c](const auto& m) { c.onHeartbeat(m); }));
  c.subs.push_back(bus.subscribe<grtc_msgs::plan_result_t>(ch::kPlanResult, [&c](const auto& m) { c.onResult(m); }));
  c.subs.push_back(bus.subscribe<grtc_msgs::plan_progress_t>(ch::kPlanProgress, [&c](const auto& m) { c.onProgress(m); }));
  c.subs.push_back(bus.subscribe<grtc_msgs::exec_status_t>(ch::kExecStatus, [&c](const auto& m) { c.onExecStatus(m); }));
  if (c.config.executor == "bridge")
    c.subs.push_back(bus.subscribe<grtc_msgs::bridge_status_t>(ch::kBridgeStatus, [&c](const auto& m) { c.onBridgeStatus(m); }));
  c.subs.push_back(bus.subscribe<grtc_msgs::action_t>(ch::kAction, [&c](const auto& m) { c.onAction(m); }));
  c.subs.push_back(bus.subscribe<grtc_msgs::plan_cancel_t>(ch::kPlanCancel, [&c](const auto& m) { c.onCancel(m); }));
  c.note(fmt::format("session {}: source {}, log {}", c.session_id, c.config.source, c.log->path()));
}

Coordinator::~Coordinator() {
  stop();
  if (impl_->session_thread.joinable()) impl_->session_thread.join();
}

void Coordinator::stop() {
  impl_->stop_requested = true;
  impl_->changed.notify_all();
}

void Coordinator::tick() {
  Impl& c = *impl_;
  bool start = false;
  {
    std::lock_guard<std::mutex> lock(c.mutex);
    if (!c.started && !c.finished) {
      if (c.scene && c.startStateReady() && c.aliveWorkers() >= c.config.min_workers) {
        start = true;
      } else if (secondsSince(c.created) > c.config.system_wait_s) {
        const char* missing = !c.scene                                         ? "state server"
                              : !c.world                                       ? "world state"
                              : c.aliveWorkers() < c.config.min_workers        ? "workers"
                              : !c.bridgeAlive()                               ? "robot bridge"
                                                                               : "observed start state";
        spdlog::error("{}: no {} within {:.0f} s (scene {}, world state {}, {} of {} workers{})", c.session_id, missing,
                      c.config.system_wait_s, c.scene ? "yes" : "no", c.world ? "yes" : "no", c.aliveWorkers(),
                      c.config.min_workers,
                      c.config.executor == "bridge" ? fmt::format(", bridge {}", c.bridgeAlive() ? "yes" : "no") : "");
        c.exit_code = kExitUnavailable;
        c.state = "failed";
        c.result.failure_reason = "system_unavailable";
        c.finished = true;
      }
    }
    if (start) {
      c.started = true;
      c.session_t0 = Clock::now();
      c.state = "guidance";
      c.note(fmt::format("session {} starts on {} from state {} with {} worker(s)", c.session_id, c.scene_name,
                         c.world->state_id, c.aliveWorkers()));
      const sim::Snapshot start_state(c.world->snapshot.begin(), c.world->snapshot.end());
      c.session_start = start_state;
      const auto scene = c.scene;
      c.session_thread = std::thread([&c, scene, start_state] {
        Verifier verifier(scene);
        RemoteSolver solver(c, verifier);
        RemoteExecutor executor(c, verifier);
        // With two workers or more, one keeps planning the reach from the
        // latest state while the others plan the actions (issue 12 §3).
        RemoteSolver beside_solver(c, verifier, true);
        planner::ThreadedBackgroundReach beside(beside_solver, [&c] {
          std::lock_guard<std::mutex> lock(c.mutex);
          return c.aliveWorkers() >= 2;
        });
        planner::SessionBackends backends{&solver, &executor, [&c] { return c.stop_requested.load(); }};
        if (c.config.reach_beside) backends.background_reach = &beside;
        backends.started = c.session_t0;  // one clock for the session and the console source's wait
        Clock::time_point last_line = Clock::now();
        auto on_progress = [&c, &last_line](const planner::SessionProgress& p) {
          bool publish = false;
          {
            std::lock_guard<std::mutex> lock(c.mutex);
            publish = p.phase != c.last_progress.phase || p.action_index != c.last_progress.action_index;
            c.last_progress = p;
            c.state = p.phase;
            // Long planning shows it is alive: a line every 2 s.
            if (p.phase_budget_s > 0 && secondsSince(last_line) >= 2.0) {
              last_line = Clock::now();
              c.note(fmt::format("[{:5.1f} / {:.0f} s] action {}: {} {} ({:.1f} / {:.1f} s)", p.session_elapsed_s,
                                 p.session_budget_s, p.action_index, p.phase, p.action, p.phase_elapsed_s,
                                 p.phase_budget_s));
            }
          }
          if (publish) c.publishStatus();
        };
        planner::SessionResult r;
        std::string internal_error;
        int error_exit = kExitInternal;
        try {
          OutcomeReporter source(c, *c.source);
          r = planner::runGuidedSession(scene, start_state, source, c.config.session, on_progress, backends);
          source.flush(r);
        } catch (const InputError& e) {  // a setting this scene cannot take (a grasp margin too wide)
          internal_error = e.what();
          error_exit = kExitBadInput;
          r.failure_reason = "bad_input: " + internal_error;
          spdlog::error("{}", internal_error);
        } catch (const std::exception& e) {
          internal_error = e.what();
          r.failure_reason = "error: " + internal_error;
        }
        {
          std::lock_guard<std::mutex> lock(c.mutex);
          c.result = std::move(r);
          c.state = c.result.success ? "succeeded" : "failed";
          c.exit_code = c.result.success ? kExitOk : internal_error.empty() ? kExitNoSolution : error_exit;
          c.finished = true;
        }
        c.publishStatus();
        c.changed.notify_all();
      });
    }
  }
  const bool due = secondsSince(c.last_status) >= 1.0 / c.config.status_rate_hz;
  if (due) c.publishStatus();
}

bool Coordinator::finished() const { return impl_->finished; }
int Coordinator::exitCode() const {
  std::lock_guard<std::mutex> lock(impl_->mutex);
  return impl_->exit_code;
}
const std::string& Coordinator::sessionId() const { return impl_->session_id; }
const std::string& Coordinator::logPath() const { return impl_->log->path(); }
std::shared_ptr<const sim::Scene> Coordinator::scene() const {
  std::lock_guard<std::mutex> lock(impl_->mutex);
  return impl_->scene;
}
sim::Snapshot Coordinator::startState() const {
  std::lock_guard<std::mutex> lock(impl_->mutex);
  return impl_->session_start;
}
planner::SessionResult Coordinator::result() const {
  std::lock_guard<std::mutex> lock(impl_->mutex);
  return impl_->result;
}

}  // namespace grtc::coordinator
