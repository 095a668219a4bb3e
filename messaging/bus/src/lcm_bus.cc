#include "grtc/messaging/lcm_bus.h"

#include <arpa/inet.h>
#include <fmt/format.h>
#include <netinet/in.h>

#include <cstdlib>
#include <utility>

#include "grtc/common/errors.h"

namespace grtc::msg {

std::string defaultUrl() {
  const char* env = std::getenv("LCM_DEFAULT_URL");
  return env && *env ? std::string(env) : std::string(kProjectUrl);
}

namespace {

// LCM prints its own complaint about a bad udpm address before failing; check
// it here first so the user gets one line naming the url.
void checkUdpmUrl(const std::string& url) {
  const std::string scheme = "udpm://";
  if (url.rfind(scheme, 0) != 0) return;
  const std::string rest = url.substr(scheme.size());
  const std::string hostport = rest.substr(0, rest.find('?'));
  const std::string host = hostport.substr(0, hostport.find(':'));
  in_addr addr{};
  if (!host.empty() && (inet_pton(AF_INET, host.c_str(), &addr) != 1 || !IN_MULTICAST(ntohl(addr.s_addr))))
    throw InputError(fmt::format("LCM url '{}': '{}' is not a multicast address (224.0.0.0 to 239.255.255.255)",
                                 url, host));
}

const std::string& checkedUrl(const std::string& url) {
  checkUdpmUrl(url);
  return url;
}

}  // namespace

struct LcmBus::Entry {
  LcmBus* bus;
  RawHandler handler;
  lcm::Subscription* lcm_sub = nullptr;
};

LcmBus::LcmBus(const std::string& url) : lcm_(checkedUrl(url)) {
  if (!lcm_.good())
    throw InputError(fmt::format(
        "LCM url '{}': cannot open the bus (no multicast route? see docs/distributed.md, 'Networks')", url));
}

LcmBus::~LcmBus() { alive_.reset(); }

bool LcmBus::publish(const std::string& channel, const void* data, size_t size) {
  return lcm_.publish(channel, data, static_cast<unsigned>(size)) == 0;
}

void LcmBus::trampoline(const lcm::ReceiveBuffer* rbuf, const std::string& channel, Entry* entry) {
  // Inside LCM's C loop: an exception may not cross it. The first is kept
  // and rethrown by handle() once LCM has returned.
  if (entry->bus->handler_error_) return;
  try {
    entry->handler(RawMessage{channel, rbuf->data, rbuf->data_size, rbuf->recv_utime});
  } catch (...) {
    entry->bus->handler_error_ = std::current_exception();
  }
}

Subscription LcmBus::subscribe(const std::string& channel_regex, RawHandler handler) {
  auto entry = std::make_shared<Entry>(Entry{this, std::move(handler)});
  entry->lcm_sub = lcm_.subscribeFunction(channel_regex, &LcmBus::trampoline, entry.get());
  return Subscription(alive_, [this, entry] { lcm_.unsubscribe(entry->lcm_sub); });
}

int LcmBus::handle(int timeout_ms) {
  const int r = lcm_.handleTimeout(timeout_ms);
  if (handler_error_) std::rethrow_exception(std::exchange(handler_error_, nullptr));
  return r < 0 ? -1 : r;
}

std::shared_ptr<RawBus> connect(const std::string& url) { return std::make_shared<LcmBus>(url); }

}  // namespace grtc::msg
