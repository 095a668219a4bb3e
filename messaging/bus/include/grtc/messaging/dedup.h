// De-duplication of GRTC messages by their header: LCM may deliver a
// datagram twice, late, or after its sender restarted. Used by every typed
// subscription (bus.h) and by the session replay, so both count a duplicate
// the same way.
#pragma once

#include <cstdint>
#include <string>
#include <string_view>
#include <unordered_map>
#include <utility>

#include "grtc_msgs/header_t.hpp"

namespace grtc::msg {

class Deduplicator {
 public:
  /// True if `h` is newer than the last message accepted from its sender
  /// under `key` (a channel, say): a higher seq, or a lower or equal seq but
  /// a later publish time (the sender restarted: its seq starts again at 1).
  /// Otherwise a copy or a late arrival: false.
  bool fresh(std::string_view key, const grtc_msgs::header_t& h) {
    if (last_.size() > kMaxSenders) last_.clear();  // bounded: forged sender ids cannot grow it
    std::string k;
    k.reserve(key.size() + 1 + h.sender_id.size());
    k.append(key).append(1, '\n').append(h.sender_id);
    auto& [last_seq, last_utime] = last_[k];
    if (h.seq <= last_seq && h.utime <= last_utime) return false;
    last_seq = h.seq;
    last_utime = h.utime;
    return true;
  }

 private:
  static constexpr size_t kMaxSenders = 4096;
  std::unordered_map<std::string, std::pair<int64_t, int64_t>> last_;  ///< key + sender -> (seq, utime)
};

}  // namespace grtc::msg
