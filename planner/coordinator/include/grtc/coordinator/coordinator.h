// grtc-coordinator's core: one Guided-RTC session run over the bus.
//
// The session logic is the planning core's runGuidedSession(); this class
// plugs in where subproblems are solved (worker processes, raced, re-simulated
// here before acceptance) and where plans are executed (the state server). It
// learns the scene and the current state from the state server's messages and
// the workers from their heartbeats, so it can start (or restart) at any time.
//
// Threads: the owner calls bus.handle() and tick() from one thread (LCM);
// the session runs in a thread of its own and waits on what the handlers
// deliver.
#pragma once

#include <memory>
#include <optional>
#include <string>

#include "grtc/messaging/bus.h"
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
  double worker_timeout_s = 1.0;     ///< no heartbeat this long: the worker is gone
  double resend_after_s = 1.0;       ///< a request or execution not acknowledged is sent again
  double system_wait_s = 30.0;       ///< give up if the sim or workers do not appear
  double status_rate_hz = 2.0;
  /// Plan the next action while the state server executes the last (its
  /// physics is the planner's); off: wait for every execution (a real robot).
  bool pipeline_execution = true;
  /// "sim": grtc-sim executes (its physics is the planner's). "bridge":
  /// grtc-bridge executes on a robot; the session starts from the bridge's
  /// observed start state and plans every action from the observed state
  /// after the last (pipeline_execution is off).
  std::string executor = "sim";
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

class Coordinator {
 public:
  /// Opens the session log and subscribes; throws InputError for bad
  /// configuration or an action source that cannot be made.
  Coordinator(msg::Bus& bus, CoordinatorConfig config);
  ~Coordinator();
  Coordinator(const Coordinator&) = delete;
  Coordinator& operator=(const Coordinator&) = delete;

  /// Timers: status, starting the session when the system is there, the
  /// system wait. Call after each bus.handle().
  void tick();
  /// Asks a running session to stop (cancels planning).
  void stop();

  bool finished() const;
  /// kExitOk, kExitNoSolution, or kExitUnavailable (no sim/workers in time).
  int exitCode() const;
  const std::string& sessionId() const;
  const std::string& logPath() const;
  /// Valid once finished().
  planner::SessionResult result() const;
  /// The scene and start state of the session (null / empty before it starts).
  std::shared_ptr<const sim::Scene> scene() const;
  sim::Snapshot startState() const;

  struct Impl;

 private:
  std::unique_ptr<Impl> impl_;
};

}  // namespace grtc::coordinator
