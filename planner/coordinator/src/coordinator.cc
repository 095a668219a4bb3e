#include "grtc/coordinator/coordinator.h"

#include <fmt/format.h>
#include <spdlog/spdlog.h>
#include <unistd.h>

#include <atomic>
#include <ctime>
#include <mutex>
#include <thread>

#include "grtc/common/errors.h"
#include "grtc/coordinator/console_source.h"
#include "grtc/coordinator/outcome_reporter.h"
#include "grtc/coordinator/plan_verifier.h"
#include "grtc/coordinator/remote_executor.h"
#include "grtc/coordinator/remote_solver.h"
#include "grtc/coordinator/session_record.h"
#include "grtc/coordinator/system_view.h"
#include "grtc/coordinator/worker_registry.h"
#include "grtc/messaging/channels.h"
#include "grtc/messaging/session_log.h"
#include "grtc/planner/action_source_factory.h"
#include "grtc/planner/background_reach.h"
#include "grtc_msgs/bridge_status_t.hpp"

namespace grtc::coordinator {

namespace ch = msg::channel;

namespace {

/// "s<UTC yyyymmdd-hhmmss>-<pid>".
std::string generatedSessionId(const Clock& clock) {
  const std::time_t t = static_cast<std::time_t>(clock.wallUtime() / 1000000);
  std::tm tm{};
  gmtime_r(&t, &tm);
  char buf[32];
  std::strftime(buf, sizeof buf, "%Y%m%d-%H%M%S", &tm);
  return fmt::format("s{}-{}", buf, getpid());
}

/// The configuration as the session runs it.
CoordinatorConfig resolved(CoordinatorConfig c, const Clock& clock) {
  validate(c);
  if (c.executor == ExecutorKind::kBridge) c.pipeline_execution = false;  // plan from what the robot saw
  c.session = sessionConfig(c);
  if (c.session_id.empty()) c.session_id = generatedSessionId(clock);
  return c;
}

}  // namespace

void validate(const CoordinatorConfig& c) {
  if (c.race < 1 || c.race > 16) throw InputError(fmt::format("race must be 1..16 workers, got {}", c.race));
  if (c.min_workers < 1) throw InputError(fmt::format("min workers must be at least 1, got {}", c.min_workers));
  requirePositive(c.worker_timeout_s, "worker timeout");
  requirePositive(c.resend_after_s, "resend interval");
  requirePositive(c.system_wait_s, "system wait");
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

struct Coordinator::Impl {
  Impl(msg::Bus& b, CoordinatorConfig c, const Clock& clk)
      : bus(b),
        clock(clk),
        config(resolved(std::move(c), clk)),
        session_id(config.session_id),
        created(clk.now()),
        workers(session_id, config.worker_timeout_s, config.verbose),
        system(config.executor, session_id, config.verbose),
        record(session_id, config.source, config.session.overall_time_s) {}

  msg::Bus& bus;
  const Clock& clock;
  const CoordinatorConfig config;
  const std::string session_id;
  const Clock::time_point created;
  std::unique_ptr<msg::SessionLog> log;
  std::atomic<bool> stop_requested{false};

  WorkerRegistry workers;
  SystemView system;
  SessionRecord record;
  std::atomic<int> request_counter{0};
  std::unique_ptr<planner::ActionSource> source;
  ConsoleSource* console = nullptr;  ///< `source`, when it is the console

  // Made when the session starts (on the bus thread, which alone reads
  // these pointers), used by the session's thread until it is joined.
  std::unique_ptr<PlanVerifier> verifier;
  std::unique_ptr<RemoteSolver> solver, beside_solver;
  std::unique_ptr<RemoteExecutor> executor;
  std::thread session_thread;

  std::mutex status_order;  ///< a status is built and published under it
  Clock::time_point last_status;
  std::mutex line_mutex;
  Clock::time_point last_line;  ///< the last "alive" line of long planning

  std::vector<msg::Subscription> subs;  ///< last: ends before the state it feeds

  void note(const std::string& line) const {
    if (config.verbose) spdlog::info("{}", line);
  }

  void subscribe();
  void startSession(Clock::time_point now);
  void runSession(std::shared_ptr<const sim::Scene> scene, sim::Snapshot start_state);
  void onProgress(const planner::SessionProgress& p);
  void giveUpWaiting(Clock::time_point now);
  void publishStatus();
  Coordinator::Resends resends() const;

  /// Every wait of the session's parts looks again (the clock moved, a stop).
  void wakeAll() {
    if (solver) solver->wake();
    if (beside_solver) beside_solver->wake();
    if (executor) executor->wake();
    if (console) console->wake();
  }
};

void Coordinator::Impl::subscribe() {
  subs.push_back(bus.subscribe<grtc_msgs::scene_t>(ch::kScene, [this](const auto& m) { system.onScene(m); }));
  subs.push_back(bus.subscribe<grtc_msgs::world_state_t>(ch::kWorldState, [this](const auto& m) {
    system.onWorldState(m);
    if (executor) executor->wake();
  }));
  subs.push_back(bus.subscribe<grtc_msgs::worker_heartbeat_t>(ch::kWorkerHeartbeat, [this](const auto& m) {
    if (std::optional<grtc_msgs::plan_cancel_t> c = workers.onHeartbeat(m, clock.now())) bus.publish(ch::kPlanCancel, *c);
    if (solver) solver->wake();
    if (beside_solver) beside_solver->wake();
  }));
  subs.push_back(bus.subscribe<grtc_msgs::plan_result_t>(ch::kPlanResult, [this](const auto& m) {
    if (solver) solver->onResult(m);
    if (beside_solver) beside_solver->onResult(m);
  }));
  subs.push_back(bus.subscribe<grtc_msgs::plan_progress_t>(ch::kPlanProgress, [this](const auto& m) {
    if (solver) solver->onProgress(m);
    if (beside_solver) beside_solver->onProgress(m);
  }));
  subs.push_back(bus.subscribe<grtc_msgs::exec_status_t>(ch::kExecStatus, [this](const auto& m) {
    if (executor && m.session_id == session_id) executor->onStatus(m);
  }));
  if (config.executor == ExecutorKind::kBridge)
    subs.push_back(bus.subscribe<grtc_msgs::bridge_status_t>(
        ch::kBridgeStatus, [this](const grtc_msgs::bridge_status_t&) { system.onBridgeStatus(clock.now()); }));
  subs.push_back(bus.subscribe<grtc_msgs::action_t>(ch::kAction, [this](const auto& m) {
    if (console) console->onAction(m);
  }));
  // The operator's cancel (request_id "*" for this session): the subproblem
  // being planned stops, the action fails as "cancelled", the next is asked for.
  subs.push_back(bus.subscribe<grtc_msgs::plan_cancel_t>(ch::kPlanCancel, [this](const auto& m) {
    if (!isOperatorCancel(m, bus.senderId(), session_id)) return;
    note(fmt::format("cancel from {}: {}", m.header.sender_id, m.reason));
    if (solver) solver->onOperatorCancel();
  }));
}

void Coordinator::Impl::startSession(Clock::time_point now) {
  const std::shared_ptr<const sim::Scene> scene = system.scene();
  const std::optional<WorldAt> world = system.world();
  system.keepScene();
  workers.sessionStarted();
  record.start(now, world->snapshot);
  if (console) console->sessionStarted(now);
  note(fmt::format("session {} starts on {} from state {} with {} worker(s)", session_id, system.sceneName(),
                   world->state_id, workers.alive(now)));
  verifier = std::make_unique<PlanVerifier>(scene);
  SolveSettings solve{session_id, config.race, false, config.resend_after_s, 3.0, config.verbose};
  solver = std::make_unique<RemoteSolver>(bus, clock, workers, system, *verifier, solve, request_counter,
                                          stop_requested);
  // With two workers or more, one keeps planning the reach from the latest
  // state while the others plan the actions (issue 12 §3).
  solve.beside = true;
  beside_solver = std::make_unique<RemoteSolver>(bus, clock, workers, system, *verifier, solve, request_counter,
                                                 stop_requested);
  executor = std::make_unique<RemoteExecutor>(
      bus, clock, system, *verifier,
      ExecutorSettings{session_id, config.resend_after_s, config.pipeline_execution, config.verbose}, stop_requested);
  last_line = now;
  session_thread = std::thread([this, scene, start = world->snapshot] { runSession(scene, start); });
}

void Coordinator::Impl::runSession(std::shared_ptr<const sim::Scene> scene, sim::Snapshot start_state) {
  planner::ThreadedBackgroundReach beside(*beside_solver, [this] { return workers.alive(clock.now()) >= 2; });
  planner::SessionBackends backends{solver.get(), executor.get(), [this] { return stop_requested.load(); }};
  if (config.reach_beside) backends.background_reach = &beside;
  // One clock for the session and the console source's wait. The planning
  // core keeps its budgets on the machine's steady clock: it can share our
  // start only when our clock is that clock.
  if (dynamic_cast<const SystemClock*>(&clock)) backends.started = record.startedAt();
  planner::SessionResult r;
  std::string internal_error;
  int error_exit = kExitInternal;
  try {
    OutcomeReporter reporter(bus, session_id, *source);
    r = planner::runGuidedSession(
        scene, start_state, reporter, config.session, [this](const planner::SessionProgress& p) { onProgress(p); },
        backends);
    reporter.flush(r);
  } catch (const InputError& e) {  // a setting this scene cannot take (a grasp margin too wide)
    internal_error = e.what();
    error_exit = kExitBadInput;
    r.failure_reason = "bad_input: " + internal_error;
    spdlog::error("{}", internal_error);
  } catch (const std::exception& e) {
    internal_error = e.what();
    r.failure_reason = "error: " + internal_error;
  }
  const bool success = r.success;
  record.finish(std::move(r), success ? kExitOk : internal_error.empty() ? kExitNoSolution : error_exit);
  publishStatus();
  const Coordinator::Resends n = resends();
  note(fmt::format("{}: re-sent {} plan request(s), {} exec request(s), {} cancel(s)", session_id, n.plan_requests,
                   n.exec_requests, n.cancels));
}

Coordinator::Resends Coordinator::Impl::resends() const {
  Coordinator::Resends n;
  if (solver) n.plan_requests += solver->resends();
  if (beside_solver) n.plan_requests += beside_solver->resends();
  if (executor) n.exec_requests = executor->resends();
  n.cancels = workers.cancelsResent();
  return n;
}

void Coordinator::Impl::onProgress(const planner::SessionProgress& p) {
  const bool changed = record.onProgress(p);
  {
    // Long planning shows it is alive: a line every 2 s.
    std::lock_guard<std::mutex> lock(line_mutex);
    if (p.phase_budget_s > 0 && secondsSince(clock, last_line) >= 2.0) {
      last_line = clock.now();
      note(fmt::format("[{:5.1f} / {:.0f} s] action {}: {} {} ({:.1f} / {:.1f} s)", p.session_elapsed_s,
                       p.session_budget_s, p.action_index, p.phase, p.action, p.phase_elapsed_s, p.phase_budget_s));
    }
  }
  if (changed) publishStatus();
}

void Coordinator::Impl::giveUpWaiting(Clock::time_point now) {
  const int alive = workers.alive(now);
  const bool has_scene = system.scene() != nullptr, has_world = system.world().has_value();
  const bool bridge = system.bridgeAlive(now);
  const char* missing = !has_scene                     ? "state server"
                        : !has_world                   ? "world state"
                        : alive < config.min_workers   ? "workers"
                        : !bridge                      ? "robot bridge"
                                                       : "observed start state";
  spdlog::error("{}: no {} within {:.0f} s (scene {}, world state {}, {} of {} workers{})", session_id, missing,
                config.system_wait_s, has_scene ? "yes" : "no", has_world ? "yes" : "no", alive, config.min_workers,
                config.executor == ExecutorKind::kBridge ? fmt::format(", bridge {}", bridge ? "yes" : "no") : "");
  planner::SessionResult r;
  r.failure_reason = "system_unavailable";
  record.finish(std::move(r), kExitUnavailable);
}

void Coordinator::Impl::publishStatus() {
  // Built and published under one lock: a periodic status built before the
  // final one cannot be published after it (the last status is the outcome).
  std::lock_guard<std::mutex> order(status_order);
  const Clock::time_point now = clock.now();
  grtc_msgs::session_status_t s = record.status(now);
  s.scene_id = system.sceneId();
  s.log_path = log ? log->path() : "";
  for (const ActiveRequest& a : workers.activeRequests(now, msg::MessageLimits::kMaxActive)) {
    s.active_requests.push_back(a.request_id);
    s.active_workers.push_back(a.worker_id);
  }
  s.num_active = static_cast<int32_t>(s.active_requests.size());
  last_status = now;
  bus.publish(ch::kSessionStatus, s);
}

Coordinator::Coordinator(msg::Bus& bus, CoordinatorConfig config) : Coordinator(bus, std::move(config), bus.clock()) {}

Coordinator::Coordinator(msg::Bus& bus, CoordinatorConfig config, const Clock& clock)
    : impl_(std::make_unique<Impl>(bus, std::move(config), clock)) {
  Impl& c = *impl_;
  if (c.config.source == "console") {
    auto console = std::make_unique<ConsoleSource>(bus, clock, c.session_id, c.config.session.seed,
                                                   c.config.session.overall_time_s,
                                                   0.5 * c.config.session.target_diameter_m, c.stop_requested,
                                                   c.config.verbose);
    c.console = console.get();
    c.source = std::move(console);
  } else {
    c.source = planner::makeActionSource(c.config.source, c.config.session.seed);
  }
  const std::string dir = c.config.log_dir.empty() ? msg::defaultLogDir() : c.config.log_dir;
  c.log = std::make_unique<msg::SessionLog>(bus.raw(), dir + "/" + c.session_id + ".lcmlog", clock);
  c.subscribe();
  c.note(fmt::format("session {}: source {}, log {}", c.session_id, c.config.source, c.log->path()));
}

Coordinator::~Coordinator() {
  stop();
  if (impl_->session_thread.joinable()) impl_->session_thread.join();
}

void Coordinator::requestStop() {
  spdlog::info("stopping: cancelling the session");
  Node::requestStop();
  stop();
}

void Coordinator::stop() {
  impl_->stop_requested = true;
  impl_->wakeAll();
}

Clock::duration Coordinator::step() {
  Impl& c = *impl_;
  const Clock::time_point now = c.clock.now();
  if (!c.record.started() && !c.record.finished()) {
    if (c.system.scene() && c.system.startStateReady(now) && c.workers.alive(now) >= c.config.min_workers)
      c.startSession(now);
    else if (secondsBetween(c.created, now) > c.config.system_wait_s)
      c.giveUpWaiting(now);
  }
  c.wakeAll();
  const double period_s = 1.0 / c.config.status_rate_hz;
  Clock::time_point next_status;
  {
    std::lock_guard<std::mutex> lock(c.status_order);
    next_status = after(c.last_status, period_s);
  }
  if (now >= next_status) {
    c.publishStatus();
    next_status = after(now, period_s);
  }
  return next_status - now;
}

bool Coordinator::finished() const { return impl_->record.finished(); }
int Coordinator::exitCode() const { return impl_->record.exitCode(); }
const std::string& Coordinator::sessionId() const { return impl_->session_id; }
const std::string& Coordinator::logPath() const { return impl_->log->path(); }
std::shared_ptr<const sim::Scene> Coordinator::scene() const { return impl_->system.scene(); }
sim::Snapshot Coordinator::startState() const { return impl_->record.startState(); }
planner::SessionResult Coordinator::result() const { return impl_->record.result(); }
Coordinator::Resends Coordinator::resends() const { return impl_->resends(); }

}  // namespace grtc::coordinator
