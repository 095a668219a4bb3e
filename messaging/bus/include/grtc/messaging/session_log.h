// Every datagram on the GRTC channels, written to an LCM log file as it
// arrives (lcm-logplayer and grtc-replay read it). Malformed datagrams are
// recorded too: the log is what was on the bus.
#pragma once

#include <lcm/lcm-cpp.hpp>

#include "grtc/common/clock.h"
#include "grtc/messaging/raw_bus.h"

#include <memory>
#include <string>

namespace grtc::msg {

/// Where session logs go by default: $GRTC_LOG_DIR, else
/// $XDG_STATE_HOME/grtc/sessions, else ~/.local/state/grtc/sessions.
std::string defaultLogDir();

class SessionLog {
 public:
  /// Creates the directory if needed; throws InputError if the file cannot be opened.
  /// Events are stamped with their receive time, or `clock`'s wall time
  /// when the transport gives none (MemoryBus).
  SessionLog(RawBus& bus, const std::string& path, const Clock& clock = systemClock());
  SessionLog(const SessionLog&) = delete;
  SessionLog& operator=(const SessionLog&) = delete;

  const std::string& path() const { return path_; }
  long long events() const { return events_; }

 private:
  void onRaw(const RawMessage& m);

  std::string path_;
  const Clock& clock_;
  std::unique_ptr<lcm::LogFile> file_;
  long long events_ = 0;
  Subscription sub_;  ///< last: ends before the file closes
};

}  // namespace grtc::msg
