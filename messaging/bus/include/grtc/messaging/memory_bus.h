// RawBus in memory: what is published is queued and delivered, in publish
// order, to every subscription it matches when handle() is called. No
// threads of its own, so a unit test that publishes and handles from one
// thread sees the same delivery every run.
//
// handle(timeout_ms) delivers one queued message (like LCM: one per call);
// with nothing queued it waits up to timeout_ms (real time) for another
// thread's publish, or returns 0 at once when timeout_ms is 0.
#pragma once

#include <condition_variable>
#include <deque>
#include <map>
#include <memory>
#include <mutex>
#include <regex>
#include <string>
#include <vector>

#include "grtc/messaging/raw_bus.h"

namespace grtc::msg {

class MemoryBus final : public RawBus {
 public:
  MemoryBus() = default;
  bool publish(const std::string& channel, const void* data, size_t size) override;
  Subscription subscribe(const std::string& channel_regex, RawHandler handler) override;
  int handle(int timeout_ms) override;

  /// Delivers everything queued, what handlers publish meanwhile included,
  /// up to `max` messages: the number delivered.
  int handleAll(int max = 100000);
  size_t queued() const;

  /// Test hooks: a stamp for received messages (default: 0, deterministic)
  /// and a filter that may drop a datagram on publish (loss, partitions).
  void setReceiveStamp(std::function<int64_t()> stamp) { stamp_ = std::move(stamp); }
  void setDropFilter(std::function<bool(const std::string& channel)> drop) { drop_ = std::move(drop); }

 private:
  struct Entry {
    std::regex pattern;
    RawHandler handler;
    bool active = true;
  };
  struct Datagram {
    std::string channel;
    std::vector<uint8_t> bytes;
  };

  mutable std::mutex mutex_;
  std::condition_variable arrived_;
  std::deque<Datagram> queue_;
  std::map<int, std::shared_ptr<Entry>> subs_;  ///< by id: delivery in subscription order
  int next_id_ = 0;
  std::function<int64_t()> stamp_;
  std::function<bool(const std::string&)> drop_;
  std::shared_ptr<int> alive_ = std::make_shared<int>(0);
};

}  // namespace grtc::msg
