#include "grtc/messaging/bus.h"

#include <fmt/format.h>
#include <spdlog/sinks/stdout_color_sinks.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <climits>
#include <cmath>

namespace grtc::msg {

std::string hostName() {
  char buf[256] = {};
  if (gethostname(buf, sizeof buf - 1) != 0 || !buf[0]) return "host";
  return buf;
}

std::string instanceId(std::string_view role) { return fmt::format("{}-{}-{}", role, hostName(), getpid()); }

int64_t nowUtime() { return systemClock().wallUtime(); }

void logToStderr(const std::string& role) {
  spdlog::set_default_logger(spdlog::stderr_color_mt(role));
  spdlog::set_pattern(fmt::format("[%H:%M:%S.%e] {}: %^%l%$: %v", role));
}

Bus::Bus(std::shared_ptr<RawBus> raw, std::string sender_id, const Clock& clock, BusAuth auth)
    : raw_(std::move(raw)),
      sender_id_(std::move(sender_id)),
      clock_(clock),
      auth_(std::move(auth)),
      started_utime_(clock_.wallUtime()) {}

std::string Bus::outsideWindow(int64_t utime) const {
  const int64_t now = clock_.wallUtime();
  const int64_t window = auth_.window.count();
  // Everything that matters is re-sent with a fresh header (periodic states,
  // re-sent requests), so what was published well before this process
  // started is a capture, not news.
  if (utime < started_utime_ - auth_.before_start.count())
    return fmt::format("published {:.1f} s before this process started, more than the {:g} s allowed (a replay to a "
                       "restarted node, or clocks not in sync)",
                       static_cast<double>(started_utime_ - utime) / 1e6,
                       static_cast<double>(auth_.before_start.count()) / 1e6);
  if (utime >= now - window && utime <= now + window) return "";
  return fmt::format("published {:.1f} s {} this clock, outside the {:g} s window (a replay, or clocks not in sync)",
                     std::abs(static_cast<double>(utime - now)) / 1e6, utime < now ? "before" : "after",
                     static_cast<double>(window) / 1e6);
}

bool Bus::publishRaw(const std::string& channel, const void* data, size_t size) {
  firstUse();
  {
    std::lock_guard<std::mutex> lock(counts_mutex_);
    ++countsOfLocked(channel).published;
  }
  if (!raw_->publish(channel, data, size)) {
    spdlog::warn("{}: the bus refused to publish {} bytes on {}", sender_id_, size, channel);
    return false;
  }
  return true;
}

bool Bus::handle(int timeout_ms) {
  firstUse();
  return raw_->handle(timeout_ms) >= 0;
}

bool Bus::dispatch(std::chrono::steady_clock::duration wait, int max_more) {
  firstUse();
  const auto ms = std::chrono::ceil<std::chrono::milliseconds>(std::max(wait, std::chrono::steady_clock::duration::zero()));
  int r = raw_->handle(static_cast<int>(std::min<long long>(ms.count(), INT32_MAX)));
  for (int n = 0; r > 0 && n < max_more; ++n) r = raw_->handle(0);
  if (r >= 0 || errno == EINTR) return true;  // EINTR: a signal; the owner's stop flag decides
  if (++dispatch_errors_ <= 5 || dispatch_errors_ % 1000 == 0)
    spdlog::warn("{}: the bus failed to receive (#{})", sender_id_, dispatch_errors_);
  return false;
}

void Bus::drop(std::string_view channel, Drop kind, const std::string& why) {
  long long n = 0;
  {
    std::lock_guard<std::mutex> lock(counts_mutex_);
    ChannelCounts& c = countsOfLocked(channel);
    switch (kind) {
      case Drop::kMalformed: n = ++c.malformed; break;
      case Drop::kInvalid: n = ++c.invalid; break;
      case Drop::kDuplicate: n = ++c.duplicate; return;  // routine on a lossy bus: counted, not logged
      case Drop::kRejected: n = ++c.rejected; break;
      case Drop::kUnauthenticated: n = ++c.unauthenticated; break;
    }
  }
  // The first few of each kind, then every 100th: a flood stays readable.
  if (n <= 5 || n % 100 == 0) {
    const char* what = kind == Drop::kMalformed          ? "malformed"
                       : kind == Drop::kInvalid          ? "invalid"
                       : kind == Drop::kUnauthenticated ? "unauthenticated"
                                                         : "rejected";
    spdlog::warn("{}: dropped {} message #{} on {}: {}", sender_id_, what, n, channel, why);
  }
}

void Bus::accepted(std::string_view channel, size_t bytes) {
  std::lock_guard<std::mutex> lock(counts_mutex_);
  ChannelCounts& c = countsOfLocked(channel);
  ++c.accepted;
  c.bytes += static_cast<long long>(bytes);
}

ChannelCounts& Bus::countsOfLocked(std::string_view channel) {
  auto it = counts_.find(channel);
  if (it == counts_.end()) it = counts_.emplace(std::string(channel), ChannelCounts{}).first;
  return it->second;
}

std::map<std::string, ChannelCounts> Bus::counts() const {
  std::lock_guard<std::mutex> lock(counts_mutex_);
  return {counts_.begin(), counts_.end()};
}

long long Bus::badMessages() const {
  long long n = 0;
  for (const auto& [channel, c] : counts()) n += c.bad();
  return n;
}

std::string Bus::countsSummary() const {
  std::string out;
  for (const auto& [channel, c] : counts()) {
    std::string line;
    auto add = [&](long long v, const char* what) {
      if (v) line += fmt::format("{}{} {}", line.empty() ? "" : ", ", v, what);
    };
    add(c.accepted, "accepted");
    add(c.malformed, "malformed");
    add(c.invalid, "invalid");
    add(c.duplicate, "duplicate");
    add(c.rejected, "rejected");
    add(c.unauthenticated, "unauthenticated");
    add(c.published, "published");
    if (!line.empty()) out += fmt::format("{}{}: {}", out.empty() ? "" : "; ", channel, line);
  }
  return out.empty() ? "nothing received or sent" : out;
}

}  // namespace grtc::msg
