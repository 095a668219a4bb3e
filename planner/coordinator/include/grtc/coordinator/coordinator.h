// grtc-coordinator's core: one Guided-RTC session run over the bus.
//
// The session logic is the planning core's runGuidedSession(); this class
// plugs in where subproblems are solved (worker processes, raced, re-simulated
// here before acceptance) and where plans are executed (the state server). It
// learns the scene and the current state from the state server's messages and
// the workers from their heartbeats, so it can start (or restart) at any time.
//
// Its parts, each with its own state and lock, fed typed events by the bus
// handlers here: SystemView (scene, world state, bridge), WorkerRegistry
// (heartbeats, liveness, free workers), RemoteSolver over the RemoteSolve
// state machine (dispatch, racing, resend, failover), PlanVerifier (the
// re-simulation thread), RemoteExecutor over RemoteExecution (exec requests),
// ConsoleSource and OutcomeReporter (the operator's actions, suggestions and
// outcomes) and SessionRecord (the status). Time is the injected Clock's.
//
// Threads: the owner calls bus.handle() and step() from one thread (the
// handlers run there; msg::runNode does both); the session runs in a thread
// of its own and waits on what the handlers deliver (step() wakes it too, so
// a test moving a FakeClock is seen at once).
#pragma once

#include <memory>
#include <optional>
#include <string>

#include "grtc/common/clock.h"
#include "grtc/coordinator/enums.h"
#include "grtc/messaging/bus.h"
#include "grtc/messaging/node_loop.h"
#include "grtc/planner/guided_session.h"

namespace grtc::coordinator {

struct CoordinatorConfig {
  planner::GuidedConfig session;
  /// "heuristic", "heuristic-paper", "scripted:FILE" or "console" (GRTC_ACTION).
  std::string source = "heuristic";
  std::string session_id;            ///< "" = generated from the time and pid
  std::string log_dir;               ///< "" = msg::defaultLogDir()
  int race = 1;                      ///< workers per subproblem (different seeds)
  int min_workers = 1;               ///< wait for this many before starting
  double worker_timeout_s = 1.5;     ///< no heartbeat this long: the worker is gone (6 heartbeats: survives 20 % loss)
  double resend_after_s = 0.5;       ///< a request or execution not acknowledged is sent again (heartbeats come at 4 Hz)
  double system_wait_s = 30.0;       ///< give up if the sim or workers do not appear
  double status_rate_hz = 2.0;
  /// Plan the next action while the state server executes the last (its
  /// physics is the planner's); off: wait for every execution (a real robot).
  bool pipeline_execution = true;
  /// "sim": grtc-sim executes (its physics is the planner's). "bridge":
  /// grtc-bridge executes on a robot; the session starts from the bridge's
  /// observed start state and plans every action from the observed state
  /// after the last (pipeline_execution is off).
  ExecutorKind executor = ExecutorKind::kSim;
  /// Reach probes between actions (GuidedConfig::reach_probe_s). Unset: the
  /// session's for the heuristic and scripted sources, none for "console"
  /// (a probe runs before the prompt and would hold the operator) and "none"
  /// (the baseline reaches at once).
  std::optional<double> reach_probe_s;
  /// With two workers or more, the reach probes run beside the actions on a
  /// worker of their own (planner::BackgroundReach) instead of between them;
  /// with one, they interleave.
  bool reach_beside = true;
  bool verbose = true;               ///< one stderr line per dispatch/result/execution
};

/// Validates the configuration (InputError naming the field), the session's
/// settings as sessionConfig() resolves them included.
void validate(const CoordinatorConfig& config);

/// The session's settings with the coordinator's choices applied (reach
/// probes by source).
planner::GuidedConfig sessionConfig(const CoordinatorConfig& config);

class Coordinator : public msg::Node {
 public:
  /// Opens the session log and subscribes; throws InputError for bad
  /// configuration or an action source that cannot be made. Time is the
  /// bus's clock unless `clock` is given (it must outlive the Coordinator).
  Coordinator(msg::Bus& bus, CoordinatorConfig config);
  Coordinator(msg::Bus& bus, CoordinatorConfig config, const Clock& clock);
  ~Coordinator() override;
  Coordinator(const Coordinator&) = delete;
  Coordinator& operator=(const Coordinator&) = delete;

  /// Timers: status, starting the session when the system is there, the
  /// system wait; wakes the session's waits. Call after each bus.handle().
  Clock::duration step() override;
  void tick() { step(); }
  /// A stop signal: logs it and stop()s.
  void requestStop() override;
  /// Asks a running session to stop (cancels planning and waits).
  void stop();

  /// The session ended (or never started: system_unavailable).
  bool finished() const override;
  /// kExitOk, kExitNoSolution, or kExitUnavailable (no sim/workers in time).
  int exitCode() const;
  const std::string& sessionId() const;
  const std::string& logPath() const;
  /// Valid once finished().
  planner::SessionResult result() const;
  /// The scene and start state of the session (null / empty before it starts).
  std::shared_ptr<const sim::Scene> scene() const;
  sim::Snapshot startState() const;

  /// What the session sent again because something was lost on the way
  /// (issue 14 §2): plan requests not acknowledged, exec requests without an
  /// answer or whose end was not heard, cancels a worker did not hear.
  struct Resends {
    long long plan_requests = 0, exec_requests = 0, cancels = 0;
    long long total() const { return plan_requests + exec_requests + cancels; }
  };
  Resends resends() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace grtc::coordinator
