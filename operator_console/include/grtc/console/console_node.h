// The console process's node: the ConsoleModel wired to the bus. What the
// bus says (scene, world state, session status, suggestion, outcomes, the
// bridge's status) goes into the model; what the operator does (actions,
// cancel, e-stop) leaves on the bus. The TUI and the scripted driver pump
// it; tests drive it on a MemoryBus.
#pragma once

#include <vector>

#include "grtc/console/console_model.h"
#include "grtc/messaging/bus.h"

namespace grtc::console {

/// Copies of an e-stop command sent in a row: the bus is best effort and an
/// e-stop must arrive (the bridge de-duplicates them).
inline constexpr int kEstopCopies = 3;

class ConsoleNode {
 public:
  /// The model's clock is the bus's.
  ConsoleNode(msg::Bus& bus, ConsoleOptions options = {});
  ConsoleNode(const ConsoleNode&) = delete;
  ConsoleNode& operator=(const ConsoleNode&) = delete;

  ConsoleModel& model() { return model_; }
  /// Delivers what arrives within `timeout_ms`. Throws std::runtime_error
  /// when the transport fails.
  void pump(int timeout_ms);

 private:
  msg::Bus& bus_;
  ConsoleModel model_;
  std::vector<msg::Subscription> subs_;  ///< last: ends before the model
};

}  // namespace grtc::console
