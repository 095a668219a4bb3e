// Bit-flipped copies of real traffic (grtc-bus-fuzz --mutate): every datagram
// heard on the GRTC channels comes back on its channel with 1 to 3 random bits
// flipped after its fingerprint, so most copies are well formed and many
// valid: a changed worker id, a fresh seq, a moved object. Without the lab key
// such a copy can register a phantom worker or change a world state; with it
// every copy fails authentication. The copies are unsigned, or signed with
// the key given (a wrong key: forged codes that are well formed). A copy heard
// back is not mutated again. Seeded: the same traffic and seed, the same copies.
#pragma once

#include <cstdint>
#include <deque>
#include <memory>
#include <optional>
#include <random>
#include <string_view>
#include <unordered_set>
#include <vector>

#include "grtc/messaging/auth.h"

namespace grtc::fuzz {

class Mutator {
 public:
  /// `key`: signs the copies (null: unsigned).
  explicit Mutator(uint64_t seed, std::shared_ptr<const msg::LabKey> key = nullptr);

  /// The copy to publish on `channel` for a datagram heard there; nothing for
  /// one of our own copies or one too short to flip past its fingerprint.
  std::optional<std::vector<uint8_t>> copyOf(std::string_view channel, const void* data, size_t size);

  long long heard() const { return heard_; }
  long long made() const { return made_; }

 private:
  static uint64_t digestOf(std::string_view channel, const uint8_t* data, size_t size);

  std::mt19937_64 rng_;
  std::shared_ptr<const msg::LabKey> key_;
  std::unordered_set<uint64_t> ours_;  ///< digests of the copies sent (bounded by order_)
  std::deque<uint64_t> order_;
  long long heard_ = 0, made_ = 0;
};

}  // namespace grtc::fuzz
