// The transport under every GRTC node: raw datagrams on named channels, in
// the shape of Drake's DrakeLcmInterface. Three implementations: LcmBus (LCM
// over udpm or memq, the real thing), MemoryBus (in memory, deterministic,
// for unit tests) and LogBus (an LCM log file read back, for replay).
//
// Nothing here knows the message types: typed publishing, checked decoding,
// validation and de-duplication sit on top (bus.h, dedup.h).
//
// Threads: handle() from one thread; publish() from any; subscribe() and a
// Subscription's destruction from the handling thread or while nothing
// handles.
#pragma once

#include <cstddef>
#include <cstdint>
#include <functional>
#include <memory>
#include <string>
#include <string_view>

namespace grtc::msg {

/// One datagram as it arrived. `data` is valid only during the handler call.
struct RawMessage {
  std::string_view channel;
  const void* data = nullptr;
  size_t size = 0;
  int64_t recv_utime = 0;  ///< when it arrived (the log's stamp on replay)
};
using RawHandler = std::function<void(const RawMessage&)>;

/// Ends a subscription when destroyed (or on reset()). Safe to destroy after
/// its bus: then it does nothing.
class [[nodiscard]] Subscription {
 public:
  Subscription() = default;
  Subscription(std::weak_ptr<void> bus_alive, std::function<void()> unsubscribe)
      : bus_alive_(std::move(bus_alive)), unsubscribe_(std::move(unsubscribe)) {}
  Subscription(Subscription&& o) noexcept = default;
  Subscription& operator=(Subscription&& o) noexcept {
    if (this != &o) {
      reset();
      bus_alive_ = std::move(o.bus_alive_);
      unsubscribe_ = std::move(o.unsubscribe_);
    }
    return *this;
  }
  Subscription(const Subscription&) = delete;
  Subscription& operator=(const Subscription&) = delete;
  ~Subscription() { reset(); }

  void reset() {
    if (unsubscribe_ && !bus_alive_.expired()) unsubscribe_();
    unsubscribe_ = nullptr;
  }
  explicit operator bool() const { return static_cast<bool>(unsubscribe_); }

 private:
  std::weak_ptr<void> bus_alive_;
  std::function<void()> unsubscribe_;
};

class RawBus {
 public:
  virtual ~RawBus() = default;

  /// False if the transport refused (logged by the caller).
  virtual bool publish(const std::string& channel, const void* data, size_t size) = 0;

  /// `channel_regex` matches whole channel names (LCM's rule): "GRTC_.*"
  /// hears every GRTC channel.
  virtual Subscription subscribe(const std::string& channel_regex, RawHandler handler) = 0;

  /// Waits up to `timeout_ms` for a message and dispatches what arrived:
  /// the number of messages handled (0 on timeout), or -1 on a transport
  /// error (errno EINTR: a signal). A handler's exception is not swallowed:
  /// it leaves handle() (after the transport is back in a clean state).
  virtual int handle(int timeout_ms) = 0;
};

}  // namespace grtc::msg
