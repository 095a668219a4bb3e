// Internal to grtc_bus_fuzz: the seeded generator, encoding helpers and the
// per-type recipes (recipes.cc) the fuzzer draws from (bus_fuzzer.cc).
#pragma once

#include <fmt/format.h>

#include <cmath>
#include <cstdint>
#include <functional>
#include <limits>
#include <random>
#include <stdexcept>
#include <string>
#include <vector>

#include "grtc/messaging/validate.h"

namespace grtc::fuzz::detail {

using Bytes = std::vector<uint8_t>;
namespace gm = grtc_msgs;

// Portable and seeded: only mt19937_64 output and our own arithmetic.
class Rng {
 public:
  explicit Rng(uint64_t seed) : gen_(seed) {}
  uint64_t next() { return gen_(); }
  uint64_t below(uint64_t n) { return n ? next() % n : 0; }
  double unit() { return static_cast<double>(next() >> 11) * 0x1.0p-53; }
  double in(double lo, double hi) { return lo + (hi - lo) * unit(); }
  template <class V>
  const typename V::value_type& pick(const V& v) { return v[below(v.size())]; }

 private:
  std::mt19937_64 gen_;
};

template <class T>
Bytes encode(const T& m) {
  Bytes b(static_cast<size_t>(m.getEncodedSize()));
  if (m.encode(b.data(), 0, static_cast<int>(b.size())) != static_cast<int>(b.size()))
    throw std::logic_error(fmt::format("could not encode a {}", T::getTypeName()));
  return b;
}

inline int32_t readInt32(const Bytes& b, size_t at) {
  return static_cast<int32_t>((uint32_t{b[at]} << 24) | (uint32_t{b[at + 1]} << 16) | (uint32_t{b[at + 2]} << 8) |
                              uint32_t{b[at + 3]});
}
inline void writeInt32(Bytes& b, size_t at, int32_t v) {
  const auto u = static_cast<uint32_t>(v);
  for (int i = 0; i < 4; ++i) b[at + i] = static_cast<uint8_t>(u >> (24 - 8 * i));
}

inline double badDouble(Rng& rng) {
  const double values[] = {std::nan(""), std::numeric_limits<double>::infinity(),
                           -std::numeric_limits<double>::infinity(), 1e300};
  return values[rng.below(4)];
}
inline int8_t badEnum(Rng& rng, int max_valid) {  // valid values are 1..max_valid
  const int8_t values[] = {0, static_cast<int8_t>(max_valid + 1), 127, -1, -128};
  return values[rng.below(5)];
}
inline std::string word(Rng& rng, const char* prefix) { return fmt::format("{}{}", prefix, rng.below(1000)); }

// --- Per type: a plausible message (valid once given a valid header), the
// ways to grow one of its length fields by one element, and the ways to spoil
// one of its values. Sizes stay below 250 so that a length n and n+1 differ in
// their last byte only (how lengthFieldOffset finds the field).
template <class T>
struct Recipe {
  std::function<void(Rng&, T&)> plausible;
  std::vector<std::function<void(T&)>> grow;
  std::vector<std::function<void(Rng&, T&)>> spoil;
};

template <class R>
void randomControls(Rng& rng, int n, R& controls, std::vector<double>& durations) {
  for (int i = 0; i < n; ++i) {
    controls.push_back({rng.in(-0.1, 0.1), rng.in(-0.1, 0.1), rng.in(-0.1, 0.1)});
    durations.push_back(1.0);
  }
}

Recipe<gm::scene_t> sceneRecipe();
Recipe<gm::world_state_t> worldRecipe();
Recipe<gm::action_t> actionRecipe();
Recipe<gm::plan_request_t> requestRecipe();
Recipe<gm::margined_plan_request_t> marginedRequestRecipe();
Recipe<gm::plan_progress_t> progressRecipe();
Recipe<gm::plan_result_t> resultRecipe();
Recipe<gm::plan_cancel_t> cancelRecipe();
Recipe<gm::action_outcome_t> outcomeRecipe();
Recipe<gm::worker_heartbeat_t> heartbeatRecipe();
Recipe<gm::exec_request_t> execRequestRecipe();
Recipe<gm::exec_status_t> execStatusRecipe();
Recipe<gm::observed_state_t> observedRecipe();
Recipe<gm::estop_t> estopRecipe();
Recipe<gm::bridge_status_t> bridgeStatusRecipe();
Recipe<gm::session_status_t> sessionRecipe();

}  // namespace grtc::fuzz::detail
