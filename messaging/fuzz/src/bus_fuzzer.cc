#include "grtc/fuzz/bus_fuzzer.h"

#include <fmt/format.h>

#include <climits>
#include <cmath>
#include <functional>
#include <limits>
#include <optional>
#include <random>
#include <regex>
#include <stdexcept>

#include "grtc/common/errors.h"
#include "grtc/messaging/bus.h"
#include "grtc/messaging/channels.h"
#include "fuzz_support.h"

namespace grtc::fuzz {
namespace {

using namespace detail;

// --- Type-erased: what the main loop needs of one channel.
struct ChannelFuzzer {
  std::string channel;
  std::string type;
  int64_t fingerprint = 0;
  std::function<Bytes(Rng&, const gm::header_t&)> plausible;
  /// A plausible encoding and the offset of one of its int32 length fields.
  std::function<std::pair<Bytes, size_t>(Rng&, const gm::header_t&)> withLengthField;
  std::function<Bytes(Rng&, const gm::header_t&)> spoiled;
  std::function<msg::DecodeStatus(const Bytes&, std::string&)> check;
};

template <class T>
ChannelFuzzer fuzzerFor(const char* channel, Recipe<T> recipe) {
  recipe.grow.push_back([](T& m) { m.header.sender_id += "x"; });
  ChannelFuzzer f;
  f.channel = channel;
  f.type = T::getTypeName();
  f.fingerprint = T::getHash();
  auto make = [recipe](Rng& rng, const gm::header_t& h) {
    T m{};  // zeroed: the generated types leave numbers uninitialized
    recipe.plausible(rng, m);
    m.header = h;
    return m;
  };
  f.plausible = [make](Rng& rng, const gm::header_t& h) { return encode(make(rng, h)); };
  f.withLengthField = [make, recipe](Rng& rng, const gm::header_t& h) {
    const T m0 = make(rng, h);
    T m1 = m0;
    rng.pick(recipe.grow)(m1);
    const Bytes b0 = encode(m0), b1 = encode(m1);
    size_t d = 0;
    while (d < b0.size() && d < b1.size() && b0[d] == b1[d]) ++d;
    if (d < 3 || d >= b0.size() || readInt32(b0, d - 3) + 1 != readInt32(b1, d - 3))
      throw std::logic_error(fmt::format("{}: could not locate a length field", T::getTypeName()));
    return std::make_pair(b0, d - 3);
  };
  f.spoiled = [make, recipe](Rng& rng, const gm::header_t& h) {
    T m = make(rng, h);
    if (const std::string why = msg::problemIn(m); !why.empty())
      throw std::logic_error(fmt::format("plausible {} is invalid: {}", T::getTypeName(), why));
    rng.pick(recipe.spoil)(rng, m);
    return encode(m);
  };
  f.check = [](const Bytes& b, std::string& why) {
    T m;
    return msg::decodeChecked(b.data(), b.size(), m, why);
  };
  return f;
}

std::vector<ChannelFuzzer> allChannels() {
  namespace ch = msg::channel;
  return {fuzzerFor(ch::kScene, sceneRecipe()),
          fuzzerFor(ch::kWorldState, worldRecipe()),
          fuzzerFor(ch::kAction, actionRecipe()),
          fuzzerFor(ch::kSuggestion, actionRecipe()),
          fuzzerFor(ch::kPlanRequest, requestRecipe()),
          fuzzerFor(ch::kPlanRequestMargined, marginedRequestRecipe()),
          fuzzerFor(ch::kPlanProgress, progressRecipe()),
          fuzzerFor(ch::kPlanResult, resultRecipe()),
          fuzzerFor(ch::kPlanCancel, cancelRecipe()),
          fuzzerFor(ch::kWorkerHeartbeat, heartbeatRecipe()),
          fuzzerFor(ch::kExecRequest, execRequestRecipe()),
          fuzzerFor(ch::kExecStatus, execStatusRecipe()),
          fuzzerFor(ch::kSessionStatus, sessionRecipe()),
          fuzzerFor(ch::kActionOutcome, outcomeRecipe()),
          fuzzerFor(ch::kObservedState, observedRecipe()),
          fuzzerFor(ch::kEstop, estopRecipe()),
          fuzzerFor(ch::kBridgeStatus, bridgeStatusRecipe())};
}

// --channels: comma-separated regular expressions, each matching whole channel names.
std::vector<ChannelFuzzer> selectChannels(const std::string& spec) {
  std::vector<ChannelFuzzer> all = allChannels(), chosen;
  if (spec.empty()) return all;
  std::vector<bool> taken(all.size(), false);
  size_t start = 0;
  while (start <= spec.size()) {
    const size_t comma = std::min(spec.find(',', start), spec.size());
    const std::string item = spec.substr(start, comma - start);
    start = comma + 1;
    if (item.empty()) continue;
    std::regex re;
    try {
      re = std::regex(item);
    } catch (const std::regex_error& e) {
      throw InputError(fmt::format("--channels: '{}' is not a regular expression ({})", item, e.what()));
    }
    bool any = false;
    for (size_t i = 0; i < all.size(); ++i)
      if (std::regex_match(all[i].channel, re)) any = true, taken[i] = true;
    if (!any) {
      std::string names;
      for (const auto& c : all) names += (names.empty() ? "" : ", ") + c.channel;
      throw InputError(fmt::format("--channels: '{}' matches no GRTC channel ({})", item, names));
    }
  }
  for (size_t i = 0; i < all.size(); ++i)
    if (taken[i]) chosen.push_back(std::move(all[i]));
  if (chosen.empty()) throw InputError("--channels: no channel given");
  return chosen;
}

constexpr const char* kKindNames[kKinds] = {"random bytes (0-2000)",
                                            "fingerprint + random bytes",
                                            "truncated encoding",
                                            "bad length field (huge or negative)",
                                            "bad value (NaN, inf, enum out of range, ...)",
                                            "duplicate (pairs of one seq-0 message)"};

Bytes randomBytes(Rng& rng, size_t n) {
  Bytes b(n);
  for (auto& x : b) x = static_cast<uint8_t>(rng.next());
  return b;
}

int32_t badLength(Rng& rng) {
  switch (rng.below(4)) {
    case 0: return INT32_MAX;
    case 1: return static_cast<int32_t>((1u << 20) + rng.below(INT32_MAX - (1u << 20)));  // huge
    case 2: return -1;
    default: return rng.below(2) ? INT32_MIN : -static_cast<int32_t>(1 + rng.below(INT32_MAX - 1));
  }
}

}  // namespace

const char* kindName(Kind kind) { return kind >= 0 && kind < kKinds ? kKindNames[kind] : "?"; }

struct BusFuzzer::Impl {
  Impl(uint64_t seed, const std::string& spec)
      : rng(seed), channels(selectChannels(spec)), sender(fmt::format("fuzz-seed-{}", seed)) {}
  Rng rng;
  std::vector<ChannelFuzzer> channels;
  // Headers: fixed sender and times (reproducible); seq 0 unless a message is meant to be fresh.
  std::string sender;
  int64_t utime0 = 1700000000000000;
  int64_t fresh_seq = 0;
  std::optional<Datagram> pending;  ///< a duplicate's second copy
};

BusFuzzer::BusFuzzer(uint64_t seed, const std::string& channels) : impl_(std::make_unique<Impl>(seed, channels)) {}
BusFuzzer::~BusFuzzer() = default;
size_t BusFuzzer::channelCount() const { return impl_->channels.size(); }

Datagram BusFuzzer::next() {
  Impl& s = *impl_;
  Datagram d;
  if (s.pending) {
    d = std::move(*s.pending);
    s.pending.reset();
  } else {
    const ChannelFuzzer& c = s.rng.pick(s.channels);
    d.kind = static_cast<Kind>(s.rng.below(kKinds));
    d.channel = c.channel;
    const gm::header_t stale{s.sender, 0, s.utime0 + total_};
    switch (d.kind) {
      case kRandomBytes: d.bytes = randomBytes(s.rng, s.rng.below(2001)); break;
      case kFingerprint:
        d.bytes = randomBytes(s.rng, 8 + s.rng.below(2001));
        for (int i = 0; i < 8; ++i) d.bytes[i] = static_cast<uint8_t>(static_cast<uint64_t>(c.fingerprint) >> (56 - 8 * i));
        break;
      case kTruncated:
        d.bytes = c.plausible(s.rng, stale);
        d.bytes.resize(s.rng.below(d.bytes.size()));
        break;
      case kBadLength: {
        auto [b, at] = c.withLengthField(s.rng, stale);
        const int32_t length = badLength(s.rng);
        if (length >= 0 && static_cast<size_t>(length) <= b.size())
          throw std::logic_error(fmt::format("length {} fits a {}-byte datagram", length, b.size()));
        writeInt32(b, at, length);
        d.bytes = std::move(b);
        break;
      }
      case kBadValue: d.bytes = c.spoiled(s.rng, {s.sender, ++s.fresh_seq, s.utime0 + total_}); break;
      case kDuplicate:
        d.bytes = c.plausible(s.rng, stale);
        s.pending = d;
        break;
      case kKinds: break;
    }
    std::string why;
    // A bad length field is malformed by construction (it is negative or
    // larger than the datagram), and decoding it here could crash this
    // process the way it may crash a receiver (lcmtypes/README.md).
    if (d.kind != kBadLength && c.check(d.bytes, why) == msg::DecodeStatus::kOk)
      throw std::logic_error(fmt::format("a {} datagram for {} would be accepted as valid", kindName(d.kind), c.channel));
  }
  for (unsigned char x : d.channel + '\n') digest_ = (digest_ ^ x) * 1099511628211ull;
  for (uint8_t x : d.bytes) digest_ = (digest_ ^ x) * 1099511628211ull;
  ++made_[d.kind], ++total_;
  return d;
}

}  // namespace grtc::fuzz
