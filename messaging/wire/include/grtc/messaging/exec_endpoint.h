// The executor's side of the execution protocol (GRTC_EXEC_REQUEST in,
// GRTC_EXEC_STATUS out), for whoever executes plans: the state server
// (grtc-sim) and the robot bridge (grtc-bridge). Each plugs in a Runner that
// decides and does the execution; the endpoint keeps the rules both share
// (docs/sim_server.md, "Execution"; docs/bridge.md):
//
//   - a request naming the (session_id, exec_id) in flight is answered with
//     its RUNNING status (or not at all while its final status is held);
//   - one of the last `remembered_execs` finished executions: its final
//     status again, nothing runs twice (requests are idempotent);
//   - otherwise the Runner admits it or refuses it (REFUSED, counted,
//     logged); admitted, it is in flight: RUNNING at once, then when its
//     progress changed at most every status_period_s and at least every
//     alive_period_s, until the Runner finishes it with a final status,
//     which is remembered and published.
//
// Time comes from the injected clock. Single-threaded: the bus's handling
// thread calls everything.
#pragma once

#include <spdlog/spdlog.h>

#include <cstdint>
#include <deque>
#include <functional>
#include <optional>
#include <string>

#include "grtc/common/clock.h"
#include "grtc/messaging/bus.h"
#include "grtc/messaging/final_statuses.h"
#include "grtc_msgs/exec_request_t.hpp"
#include "grtc_msgs/exec_status_t.hpp"

namespace grtc::msg {

/// "<session>/<exec>" for logs; exec ids that already start with their
/// session ("<session>/e<n>", the coordinator's) are left as they are.
std::string execName(const std::string& session_id, const std::string& exec_id);
/// "running", "done", "refused", "failed".
std::string execStateName(int8_t state);

/// Why a request may not run: `reason` goes out in exec_status_t.reason,
/// `detail` into the log line.
struct ExecRefusal {
  std::string reason;
  std::string detail;
};

class ExecEndpoint {
 public:
  struct Config {
    size_t remembered_execs = 64;  ///< final statuses kept to answer repeated requests
    double status_period_s = 0.1;  ///< RUNNING with new progress at most this often
    double alive_period_s = 1.0;   ///< RUNNING without progress at least this often
    /// Refusals are logged at this level (the bridge warns: someone sent a
    /// robot a plan it must not run).
    spdlog::level::level_enum refusal_level = spdlog::level::info;
  };
  struct Stats {
    long long accepted = 0;
    long long refused = 0;
    long long repeated = 0;  ///< answered with a status already sent (in flight or remembered)
  };
  /// The execution in flight: from admission until finish().
  struct InFlight {
    grtc_msgs::exec_status_t status;  ///< RUNNING; controls_done and result_state_id advance
    std::string label;
    std::string sender;               ///< the request's header.sender_id
    int64_t start_state_id = 0;
    Clock::time_point started;
    std::optional<grtc_msgs::exec_status_t> held;  ///< the final status, decided but not yet published
  };

  /// What executes. The endpoint calls admit() for every request that
  /// repeats nothing, then begin() if it admitted it.
  class Runner {
   public:
    virtual ~Runner() = default;
    /// The refusal of `req`, in the runner's own order of rules ("busy" too:
    /// ExecEndpoint::inFlight()), or nothing to accept it. May keep what it
    /// worked out (the plan, a start snapshot) for begin().
    virtual std::optional<ExecRefusal> admit(const grtc_msgs::exec_request_t& req) = 0;
    /// The current state id: a refusal's result_state_id, an accepted plan's start.
    virtual int64_t currentStateId() const = 0;
    /// `req` is in flight (inFlight() holds it); begin executing. Its RUNNING
    /// status is published when this returns.
    virtual void begin(const grtc_msgs::exec_request_t& req) = 0;
  };

  /// Nothing is heard until listen(). `bus` and `runner` must outlive the endpoint.
  ExecEndpoint(Bus& bus, Runner& runner, Config config, const Clock& clock);
  ExecEndpoint(const ExecEndpoint&) = delete;
  ExecEndpoint& operator=(const ExecEndpoint&) = delete;

  /// Subscribes to GRTC_EXEC_REQUEST.
  void listen();
  /// One request, as the subscription hands it (tests may call it directly).
  void onRequest(const grtc_msgs::exec_request_t& req);

  const InFlight* inFlight() const { return in_flight_ ? &*in_flight_ : nullptr; }
  /// Progress of the execution in flight (result_state_id: paced executions
  /// commit states as they go).
  void progress(int32_t controls_done, std::optional<int64_t> result_state_id = std::nullopt);
  /// Publishes the RUNNING status if it is due (see the top of this file).
  void reportProgress();
  /// The running status turned final: `state` (DONE / FAILED) and `reason`.
  grtc_msgs::exec_status_t outcome(int8_t state, const std::string& reason) const;
  /// The final status is known but waits (the bridge reports once the state
  /// server adopted what it observed): repeats are not answered meanwhile.
  void hold(grtc_msgs::exec_status_t final_status);
  /// Ends the execution in flight: `final_status` is remembered, then
  /// `before_publish` runs (the state server publishes and saves the
  /// resulting state there, so the state comes before the status), then it
  /// is published.
  void finish(const grtc_msgs::exec_status_t& final_status, const std::function<void()>& before_publish = {});

  /// Publishes a status as it is (a remembered one at start, say).
  void publish(grtc_msgs::exec_status_t status);
  /// Final statuses, oldest first (for a state file), and their restore.
  const std::deque<grtc_msgs::exec_status_t>& remembered() const { return recent_.all(); }
  void restore(std::deque<grtc_msgs::exec_status_t> statuses) { recent_.assign(std::move(statuses)); }

  Stats stats() const { return stats_; }
  /// "<exec_id>: <reason>" of the last refusal ("" if none).
  const std::string& lastRefusal() const { return last_refusal_; }

 private:
  void refuse(const grtc_msgs::exec_request_t& req, const ExecRefusal& why);

  Bus& bus_;
  Runner& runner_;
  Config config_;
  const Clock& clock_;
  FinalStatuses recent_;
  std::optional<InFlight> in_flight_;
  Clock::time_point last_status_{};
  int32_t published_done_ = 0;  ///< controls_done of the last RUNNING status sent
  Stats stats_;
  std::string last_refusal_;
  Subscription sub_;  ///< last: ends first
};

}  // namespace grtc::msg
