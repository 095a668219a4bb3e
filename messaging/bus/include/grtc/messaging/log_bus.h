// RawBus over an LCM log file (a session log, lcm-logger's output): each
// handle() delivers the log's next event to the subscriptions it matches,
// with the log's own receive stamp. Publishing is refused: a log is read.
#pragma once

#include <lcm/lcm-cpp.hpp>

#include <map>
#include <memory>
#include <regex>
#include <string>

#include "grtc/messaging/raw_bus.h"

namespace grtc::msg {

class LogBus final : public RawBus {
 public:
  /// Throws InputError naming the file when it cannot be opened.
  explicit LogBus(const std::string& path);

  bool publish(const std::string& channel, const void* data, size_t size) override;
  Subscription subscribe(const std::string& channel_regex, RawHandler handler) override;
  /// The next event (timeout ignored): 1, or 0 at the end of the log.
  int handle(int timeout_ms) override;

  bool atEnd() const { return at_end_; }
  /// Events read so far (every event, matched by a subscription or not).
  long long events() const { return events_; }

 private:
  struct Entry {
    std::regex pattern;
    RawHandler handler;
  };
  std::string path_;
  lcm::LogFile file_;
  std::map<int, std::shared_ptr<Entry>> subs_;
  int next_id_ = 0;
  bool at_end_ = false;
  long long events_ = 0;
  std::shared_ptr<int> alive_ = std::make_shared<int>(0);
};

}  // namespace grtc::msg
