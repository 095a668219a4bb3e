#include "grtc/fuzz/mutator.h"

#include <cstring>

namespace grtc::fuzz {

namespace {
constexpr size_t kFingerprintBytes = 8;
constexpr size_t kRemembered = 4096;
}  // namespace

Mutator::Mutator(uint64_t seed, std::shared_ptr<const msg::LabKey> key) : rng_(seed), key_(std::move(key)) {}

uint64_t Mutator::digestOf(std::string_view channel, const uint8_t* data, size_t size) {
  uint64_t h = 14695981039346656037ull;  // FNV-1a
  auto add = [&h](uint8_t b) { h = (h ^ b) * 1099511628211ull; };
  for (char c : channel) add(static_cast<uint8_t>(c));
  add(0);
  for (size_t i = 0; i < size; ++i) add(data[i]);
  return h;
}

std::optional<std::vector<uint8_t>> Mutator::copyOf(std::string_view channel, const void* data, size_t size) {
  const auto* bytes = static_cast<const uint8_t*>(data);
  if (ours_.count(digestOf(channel, bytes, size))) return std::nullopt;
  ++heard_;
  const size_t body = msg::untaggedSize(data, size);  // the original's tag is dropped
  if (body <= kFingerprintBytes) return std::nullopt;
  std::vector<uint8_t> copy(bytes, bytes + body);
  const int flips = 1 + static_cast<int>(rng_() % 3);
  for (int i = 0; i < flips; ++i) {
    const size_t at = kFingerprintBytes + rng_() % (body - kFingerprintBytes);
    copy[at] ^= static_cast<uint8_t>(1u << (rng_() % 8));
  }
  if (key_) copy = msg::signDatagram(*key_, channel, copy.data(), copy.size());
  const uint64_t d = digestOf(channel, copy.data(), copy.size());
  if (ours_.insert(d).second) order_.push_back(d);
  if (order_.size() > kRemembered) {
    ours_.erase(order_.front());
    order_.pop_front();
  }
  ++made_;
  return copy;
}

}  // namespace grtc::fuzz
