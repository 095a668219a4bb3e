// RawBus in memory: what is published is queued and delivered, in publish
// order, to every subscription it matches when handle() is called. No
// threads of its own, so a unit test that publishes and handles from one
// thread sees the same delivery every run. Test hooks make the faults of a
// real network, deterministically: loss, duplication and reordering
// (setFaults).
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

  /// What happens to one datagram on its way.
  struct Fault {
    bool drop = false;  ///< lost
    int copies = 1;     ///< delivered this many times (duplicated when > 1)
    int delay = 0;      ///< held back until this many later datagrams have been queued (reordered)
  };
  /// Decides the fault of every datagram published from now on (after the
  /// drop filter); called under the bus's lock: it may not use the bus.
  void setFaults(std::function<Fault(const std::string& channel)> faults) { faults_ = std::move(faults); }
  /// Queues every datagram still held back by a delay.
  void releaseHeld();
  /// Datagrams held back by a delay.
  size_t held() const;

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
  std::deque<std::pair<int, Datagram>> held_;  ///< (later datagrams still to wait for, datagram)
  std::map<int, std::shared_ptr<Entry>> subs_;  ///< by id: delivery in subscription order
  int next_id_ = 0;
  std::function<int64_t()> stamp_;
  std::function<bool(const std::string&)> drop_;
  std::function<Fault(const std::string&)> faults_;
  std::shared_ptr<int> alive_ = std::make_shared<int>(0);
};

}  // namespace grtc::msg
