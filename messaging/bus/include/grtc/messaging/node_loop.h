// The one run loop of every process main: a node (state server, worker,
// coordinator, bridge, console, robot driver) is a library object with a
// step(); the loop hands it what arrives on the bus and steps it, until a
// stop signal or the node says it is finished. Tests do not use the loop:
// they call the bus's handle() and the node's step() themselves, on a
// MemoryBus and a FakeClock.
#pragma once

#include <atomic>
#include <chrono>

#include "grtc/common/clock.h"
#include "grtc/messaging/bus.h"

namespace grtc::msg {

class Node {
 public:
  virtual ~Node() = default;
  /// Does what is due at the node's clock's now (timers, resends, watchdogs,
  /// a slice of execution) and says how soon it wants to be stepped again.
  virtual Clock::duration step() = 0;
  /// Called once when a stop signal arrives. A node that needs to wind down
  /// (cancel planning, brake a robot) starts it here and reports finished()
  /// when done.
  virtual void requestStop() { stop_requested_ = true; }
  /// The loop ends when this turns true. Default: once a stop was requested.
  virtual bool finished() const { return stop_requested_; }
  bool stopRequested() const { return stop_requested_; }

 private:
  bool stop_requested_ = false;
};

struct NodeLoopOptions {
  /// Longest wait for the bus between steps (a node wanting sooner says so).
  std::chrono::milliseconds max_wait{50};
  /// After finished(): keep dispatching this long so the last messages (a
  /// final status, cancels) leave and reach the session log.
  std::chrono::milliseconds linger{0};
};

/// Runs `node` on `bus` until node.finished(); when `stop` turns true (a
/// signal: common/stop_signals.h), node.requestStop() is called once.
/// Transport errors are logged rate-limited by the bus; the loop backs off
/// 10 ms after one so a broken socket cannot spin a core.
void runNode(Bus& bus, Node& node, const std::atomic<bool>& stop, NodeLoopOptions options = {});

}  // namespace grtc::msg
