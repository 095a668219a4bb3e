// Every datagram on the GRTC channels, written to an LCM log file as it
// arrives (lcm-logplayer and grtc-replay read it). Malformed datagrams are
// recorded too: the log is what was on the bus.
#pragma once

#include <lcm/lcm-cpp.hpp>

#include <memory>
#include <string>

namespace grtc::msg {

/// Where session logs go by default: $GRTC_LOG_DIR, else
/// $XDG_STATE_HOME/grtc/sessions, else ~/.local/state/grtc/sessions.
std::string defaultLogDir();

class SessionLog {
 public:
  /// Creates the directory if needed; throws InputError if the file cannot be opened.
  SessionLog(lcm::LCM& lcm, const std::string& path);
  ~SessionLog();
  SessionLog(const SessionLog&) = delete;
  SessionLog& operator=(const SessionLog&) = delete;

  const std::string& path() const { return path_; }
  long long events() const { return events_; }

 private:
  void onRaw(const lcm::ReceiveBuffer* rbuf, const std::string& channel);

  lcm::LCM& lcm_;
  std::string path_;
  std::unique_ptr<lcm::LogFile> file_;
  lcm::Subscription* sub_ = nullptr;
  long long events_ = 0;
};

}  // namespace grtc::msg
