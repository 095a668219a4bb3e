#include "grtc/messaging/memory_bus.h"

#include <algorithm>
#include <chrono>

namespace grtc::msg {

bool MemoryBus::publish(const std::string& channel, const void* data, size_t size) {
  {
    std::lock_guard<std::mutex> lock(mutex_);
    if (drop_ && drop_(channel)) return true;  // lost on the way, as a datagram is
    const Fault fault = faults_ ? faults_(channel) : Fault{};
    if (fault.drop) return true;
    const auto* bytes = static_cast<const uint8_t*>(data);
    const Datagram d{channel, std::vector<uint8_t>(bytes, bytes + size)};
    // Those held back count this one; the ones it completes follow it.
    std::deque<Datagram> due;
    for (auto it = held_.begin(); it != held_.end();)
      if (--it->first <= 0) {
        due.push_back(std::move(it->second));
        it = held_.erase(it);
      } else {
        ++it;
      }
    for (int k = 0; k < std::max(fault.copies, 1); ++k) {
      if (fault.delay > 0)
        held_.emplace_back(fault.delay, d);
      else
        queue_.push_back(d);
    }
    for (Datagram& x : due) queue_.push_back(std::move(x));
  }
  arrived_.notify_all();
  return true;
}

Subscription MemoryBus::subscribe(const std::string& channel_regex, RawHandler handler) {
  std::lock_guard<std::mutex> lock(mutex_);
  const int id = next_id_++;
  subs_[id] = std::make_shared<Entry>(Entry{std::regex(channel_regex), std::move(handler)});
  return Subscription(alive_, [this, id] {
    std::lock_guard<std::mutex> lock(mutex_);
    if (auto it = subs_.find(id); it != subs_.end()) {
      it->second->active = false;  // a delivery in progress skips it from now on
      subs_.erase(it);
    }
  });
}

int MemoryBus::handle(int timeout_ms) {
  Datagram d;
  std::vector<std::shared_ptr<Entry>> targets;
  {
    std::unique_lock<std::mutex> lock(mutex_);
    if (queue_.empty() && timeout_ms > 0)
      arrived_.wait_for(lock, std::chrono::milliseconds(timeout_ms), [this] { return !queue_.empty(); });
    if (queue_.empty()) return 0;
    d = std::move(queue_.front());
    queue_.pop_front();
    for (const auto& [id, entry] : subs_)
      if (std::regex_match(d.channel, entry->pattern)) targets.push_back(entry);
  }
  const RawMessage m{d.channel, d.bytes.data(), d.bytes.size(), stamp_ ? stamp_() : 0};
  for (const auto& entry : targets)
    if (entry->active) entry->handler(m);  // an exception leaves handle(); the queue is consistent
  return 1;
}

int MemoryBus::handleAll(int max) {
  int n = 0;
  while (n < max && handle(0) > 0) ++n;
  return n;
}

void MemoryBus::releaseHeld() {
  {
    std::lock_guard<std::mutex> lock(mutex_);
    for (auto& [n, d] : held_) queue_.push_back(std::move(d));
    held_.clear();
  }
  arrived_.notify_all();
}

size_t MemoryBus::held() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return held_.size();
}

size_t MemoryBus::queued() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return queue_.size();
}

}  // namespace grtc::msg
