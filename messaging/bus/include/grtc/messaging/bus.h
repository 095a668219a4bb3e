// The typed bus a node talks through, over any RawBus (raw_bus.h): every
// message published with a filled header, every message received decoded
// defensively, validated, de-duplicated and only then handed to its handler
// (ARCHITECTURE.md, "Rules every process keeps").
//
// Receiving, in order: shorter than a fingerprint or the wrong fingerprint ->
// "malformed"; decode() failing, throwing, or not consuming the datagram
// exactly -> "malformed" (the generated decoders are hardened against huge
// length fields, cmake/harden_lcm_decoders.cmake); problemIn() -> "invalid";
// a (sender, seq) not newer than the last seen by that subscription ->
// "duplicate" (dedup.h). A handler refusing the message by throwing
// InputError -> "rejected".
//
// With a lab key (auth.h), publish() signs, and before anything else a
// datagram without a tag the key verifies -> "unauthenticated" (never
// decoded); after validation a signed header whose utime is outside the
// window of this bus's wall clock, or published more than
// BusAuth::before_start before this bus was made (a capture replayed to a
// restarted node, whose de-duplication is gone) -> "unauthenticated" too. The one
// exception: an e-stop ENGAGE (estop_t COMMAND_ENGAGE on GRTC_ESTOP) is
// obeyed signed or not, and an unsigned one never enters de-duplication (a
// forged one cannot make a later genuine one look old); a RESET must be
// signed. Without a key nothing is signed or checked, and a tag after an
// encoding is ignored. Each drop is counted and logged (rate-limited);
// the process keeps running. Any other exception from a handler is a bug: it
// is counted as rejected too and then leaves handle()/dispatch() to the
// caller.
//
// Threads: handle() from one thread only; publish() from any.
#pragma once

#include <spdlog/spdlog.h>

#include <atomic>
#include <chrono>
#include <cstdint>
#include <functional>
#include <map>
#include <memory>
#include <mutex>
#include <string>
#include <string_view>
#include <type_traits>
#include <vector>

#include "grtc/common/clock.h"
#include "grtc/common/errors.h"
#include "grtc/messaging/auth.h"
#include "grtc/messaging/channels.h"
#include "grtc/messaging/dedup.h"
#include "grtc/messaging/raw_bus.h"
#include "grtc/messaging/validate.h"
#include "grtc_msgs/estop_t.hpp"

namespace grtc::msg {

/// "<role>-<host>-<pid>": unique per process on a network.
std::string instanceId(std::string_view role);
std::string hostName();
/// The system clock's wall time in microseconds (systemClock().wallUtime()).
int64_t nowUtime();

/// Process logs go to stderr ("[time] role: [level] message"): stdout is for
/// results (--json). Every process main calls this first.
void logToStderr(const std::string& role);

struct ChannelCounts {
  long long accepted = 0, malformed = 0, invalid = 0, duplicate = 0, rejected = 0, unauthenticated = 0;
  long long bytes = 0;  ///< of accepted messages
  long long published = 0;  ///< sent by this bus on the channel (the sender's side of a delivery ratio)
  long long bad() const { return malformed + invalid + rejected + unauthenticated; }
};

enum class DecodeStatus { kOk, kMalformed, kInvalid };

/// Decodes one datagram as a T without trusting it: size and fingerprint
/// first, decode() guarded, then problemIn(). `why` says what failed.
/// An authentication tag after the encoding (auth.h) is allowed, not
/// checked. Used by Bus and by anything reading logs.
template <class T>
DecodeStatus decodeChecked(const void* data, size_t size, T& msg, std::string& why) {
  if (size < 8) return why = "shorter than a type fingerprint", DecodeStatus::kMalformed;
  if (size > (1u << 30)) return why = "larger than any GRTC message", DecodeStatus::kMalformed;
  uint64_t hash = 0;
  const auto* bytes = static_cast<const uint8_t*>(data);
  for (int i = 0; i < 8; ++i) hash = (hash << 8) | bytes[i];
  if (hash != static_cast<uint64_t>(T::getHash())) return why = "wrong type fingerprint", DecodeStatus::kMalformed;
  int used = -1;
  try {
    used = msg.decode(data, 0, static_cast<int>(size));
  } catch (const std::exception& e) {
    return why = std::string("decode threw: ") + e.what(), DecodeStatus::kMalformed;
  }
  if (used >= 0 && static_cast<size_t>(used) == untaggedSize(data, size)) used = static_cast<int>(size);
  if (used != static_cast<int>(size))
    return why = used < 0 ? "truncated or bad length field" : "trailing bytes", DecodeStatus::kMalformed;
  why = problemIn(msg);
  return why.empty() ? DecodeStatus::kOk : DecodeStatus::kInvalid;
}

/// True for what is obeyed without authentication: an e-stop ENGAGE.
template <class T>
bool obeyedUnsigned(std::string_view, const T&) {
  return false;
}
inline bool obeyedUnsigned(std::string_view channel, const grtc_msgs::estop_t& m) {
  return channel == channel::kEstop && m.command == grtc_msgs::estop_t::COMMAND_ENGAGE;
}

/// Encodes `msg` (empty on failure).
template <class T>
std::vector<uint8_t> encode(const T& msg) {
  std::vector<uint8_t> buf(static_cast<size_t>(msg.getEncodedSize()));
  if (msg.encode(buf.data(), 0, static_cast<int>(buf.size())) != static_cast<int>(buf.size())) buf.clear();
  return buf;
}

class Bus {
 public:
  /// `raw` may be shared by several Buses (nodes of one process, tests).
  /// `auth`: the lab key (none: nothing signed or checked) and the window.
  Bus(std::shared_ptr<RawBus> raw, std::string sender_id, const Clock& clock = systemClock(), BusAuth auth = {});
  Bus(const Bus&) = delete;
  Bus& operator=(const Bus&) = delete;

  const std::string& senderId() const { return sender_id_; }
  RawBus& raw() { return *raw_; }
  const Clock& clock() const { return clock_; }
  bool authenticated() const { return static_cast<bool>(auth_.key); }

  /// Fills msg.header (sender, next seq, now), signs with the lab key if the
  /// bus has one, and publishes. False if the transport refused.
  template <class T>
  bool publish(const std::string& channel, T& msg) {
    std::lock_guard<std::mutex> lock(publish_mutex_);
    msg.header.sender_id = sender_id_;
    msg.header.seq = ++seq_;
    msg.header.utime = clock_.wallUtime();
    const std::vector<uint8_t> buf = encode(msg);
    if (buf.empty()) {
      spdlog::error("{}: could not encode a message for {}", sender_id_, channel);
      return false;
    }
    if (auth_.key) {
      const std::vector<uint8_t> signed_buf = signDatagram(*auth_.key, channel, buf.data(), buf.size());
      return publishRaw(channel, signed_buf.data(), signed_buf.size());
    }
    return publishRaw(channel, buf.data(), buf.size());
  }

  /// Raw bytes, no header, not signed (the fault injector uses it; so do tests).
  bool publishRaw(const std::string& channel, const void* data, size_t size);

  /// Every valid, new T on `channel` goes to `handler` until the returned
  /// Subscription is destroyed.
  template <class T>
  Subscription subscribe(const std::string& channel, std::function<void(const T&)> handler) {
    auto dedup = std::make_shared<Deduplicator>();
    std::weak_ptr<int> alive = alive_;  // a subscription outliving its Bus hears nothing
    return raw_->subscribe(channel, [this, alive, dedup, handler = std::move(handler)](const RawMessage& m) {
      if (alive.expired()) return;
      T msg;
      if (!decodeInto(m, msg, *dedup)) return;
      try {
        handler(msg);
      } catch (const InputError& e) {
        drop(m.channel, Drop::kRejected, e.what());
      } catch (const std::exception& e) {
        drop(m.channel, Drop::kRejected, std::string("handler failed: ") + e.what());
        throw;
      }
    });
  }

  /// Dispatches what arrives within `timeout_ms`. False on a transport error.
  bool handle(int timeout_ms);
  /// One turn of a single-threaded process loop: waits up to `wait` (rounded
  /// up to whole ms: a wait for a duty 0.4 ms away must not spin) for a
  /// message, then dispatches what is queued, at most `max_more` more, so a
  /// flood cannot starve the caller's own work. False on a transport error
  /// other than a signal (logged, rate-limited); the caller decides how to
  /// back off.
  bool dispatch(std::chrono::steady_clock::duration wait, int max_more = 1000);

  std::map<std::string, ChannelCounts> counts() const;
  long long badMessages() const;
  /// "GRTC_PLAN_REQUEST: 3 accepted, 1000 malformed, 4 published; ..." (non-zero counts only).
  std::string countsSummary() const;

 private:
  enum class Drop { kMalformed, kInvalid, kDuplicate, kRejected, kUnauthenticated };
  void drop(std::string_view channel, Drop kind, const std::string& why);
  void accepted(std::string_view channel, size_t bytes);
  /// The counts of `channel`, made on first use; counts_mutex_ held.
  ChannelCounts& countsOfLocked(std::string_view channel);

  /// True and `msg` filled when the datagram is a well-formed, valid, new T.
  template <class T>
  bool decodeInto(const RawMessage& m, T& msg, Deduplicator& dedup) {
    std::string why, unauthenticated;
    if (auth_.key) {
      unauthenticated = authProblem(*auth_.key, m.channel, m.data, m.size);
      // Only an e-stop may be looked at unsigned (obeyedUnsigned decides on the decoded message).
      if (!unauthenticated.empty() && !std::is_same_v<T, grtc_msgs::estop_t>)
        return drop(m.channel, Drop::kUnauthenticated, unauthenticated), false;
    }
    switch (decodeChecked(m.data, m.size, msg, why)) {
      case DecodeStatus::kMalformed: return drop(m.channel, Drop::kMalformed, why), false;
      case DecodeStatus::kInvalid: return drop(m.channel, Drop::kInvalid, why), false;
      case DecodeStatus::kOk: break;
    }
    if (auth_.key && unauthenticated.empty()) unauthenticated = outsideWindow(msg.header.utime);
    if (!unauthenticated.empty()) {
      if (!obeyedUnsigned(m.channel, msg)) return drop(m.channel, Drop::kUnauthenticated, unauthenticated), false;
      accepted(m.channel, m.size);  // an ENGAGE: obeyed, and kept out of de-duplication
      return true;
    }
    bool fresh;
    {
      std::lock_guard<std::mutex> lock(counts_mutex_);
      fresh = dedup.fresh(m.channel, msg.header);
    }
    if (!fresh) return drop(m.channel, Drop::kDuplicate, "duplicate or stale"), false;
    accepted(m.channel, m.size);
    return true;
  }

  /// Empty if `utime` is within the window of now, else why not.
  std::string outsideWindow(int64_t utime) const;
  /// On the first publish or receive: the authentication line (BusAuth::announce).
  void firstUse() {
    if (auth_.announce && !announced_.exchange(true)) announceAuth(auth_);
  }

  std::shared_ptr<RawBus> raw_;
  std::string sender_id_;
  const Clock& clock_;
  BusAuth auth_;
  const int64_t started_utime_;  ///< the wall clock when this bus was made (BusAuth::before_start)
  std::atomic<bool> announced_{false};
  std::mutex publish_mutex_;
  int64_t seq_ = 0;
  int dispatch_errors_ = 0;
  mutable std::mutex counts_mutex_;
  std::map<std::string, ChannelCounts, std::less<>> counts_;
  std::shared_ptr<int> alive_ = std::make_shared<int>(0);
};

}  // namespace grtc::msg
