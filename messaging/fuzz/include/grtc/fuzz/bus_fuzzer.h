// Hostile datagrams for every GRTC channel (grtc-bus-fuzz, and tests that
// check a node drops them): the recipes of each message type and the seeded
// generator.
//
// Kinds, drawn uniformly, each on a channel drawn uniformly from the chosen ones:
//   random bytes              0-2000 random bytes
//   fingerprint + garbage     the channel type's 8-byte fingerprint, then 0-2000 random bytes
//   truncated encoding        a well-formed message of the channel's type cut at a random byte
//   bad length field          a well-formed encoding with one string length or array count
//                             overwritten by a huge (2^20 .. 2^31-1) or negative value
//   bad value                 a well-formed, fresh message with NaN/inf in a double, an
//                             out-of-range enum or another value validation must refuse
//   duplicate                 the same well-formed message twice (a pair of datagrams)
//
// Nothing it makes can change a session: every message is addressed to session
// "fuzz" and worker "fuzz-nobody", the well-formed ones other than "bad value"
// carry header.seq 0 (refused by header validation before de-duplication), and
// every datagram is checked with msg::decodeChecked before it is handed out:
// one that would decode as a valid message is a bug here (std::logic_error).
// Same seed, same datagrams, byte for byte (digest()).
#pragma once

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

namespace grtc::fuzz {

enum Kind { kRandomBytes, kFingerprint, kTruncated, kBadLength, kBadValue, kDuplicate, kKinds };
/// "random bytes (0-2000)", ...
const char* kindName(Kind kind);

struct Datagram {
  Kind kind = kRandomBytes;
  std::string channel;
  std::vector<uint8_t> bytes;
};

class BusFuzzer {
 public:
  /// `channels`: comma-separated regular expressions matching whole channel
  /// names ("" = every GRTC channel); InputError naming a bad or unmatched one.
  BusFuzzer(uint64_t seed, const std::string& channels = "");
  ~BusFuzzer();

  /// The next datagram (a duplicate's second copy is the next call's).
  Datagram next();

  size_t channelCount() const;
  long long made(Kind kind) const { return made_[kind]; }
  long long total() const { return total_; }
  /// FNV-1a over every channel name and datagram handed out.
  uint64_t digest() const { return digest_; }

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
  long long made_[kKinds] = {};
  long long total_ = 0;
  uint64_t digest_ = 14695981039346656037ull;
};

}  // namespace grtc::fuzz
