// RawBus over LCM (udpm:// between processes, memq:// inside one).
#pragma once

#include <lcm/lcm-cpp.hpp>

#include <exception>
#include <memory>
#include <string>

#include "grtc/messaging/raw_bus.h"

namespace grtc::msg {

/// ttl=0 (this host only), a group and port of this project's own: two labs'
/// systems on one network do not hear each other by accident.
inline constexpr const char* kProjectUrl = "udpm://239.255.76.91:7691?ttl=0";

/// LCM_DEFAULT_URL if set, else kProjectUrl.
std::string defaultUrl();
/// The url of a --lcm-url flag value ("" means defaultUrl()).
inline std::string resolveUrl(const std::string& flag) { return flag.empty() ? defaultUrl() : flag; }

class LcmBus final : public RawBus {
 public:
  /// Opens LCM; throws InputError naming the url when it cannot (typically
  /// no multicast route: see docs/distributed.md).
  explicit LcmBus(const std::string& url);
  ~LcmBus() override;

  bool publish(const std::string& channel, const void* data, size_t size) override;
  Subscription subscribe(const std::string& channel_regex, RawHandler handler) override;
  int handle(int timeout_ms) override;

 private:
  struct Entry;
  static void trampoline(const lcm::ReceiveBuffer* rbuf, const std::string& channel, Entry* entry);

  lcm::LCM lcm_;
  std::shared_ptr<int> alive_ = std::make_shared<int>(0);
  std::exception_ptr handler_error_;  ///< thrown by a handler inside LCM's C loop, rethrown after it
};

/// An LcmBus on `url` (InputError when it cannot be opened).
std::shared_ptr<RawBus> connect(const std::string& url);

}  // namespace grtc::msg
