// grtc-bus-fuzz: publish hostile datagrams on the GRTC channels, to check that
// every process drops them, counts them and keeps running (ARCHITECTURE.md,
// "Rules every process keeps").
//
// Kinds, drawn uniformly, each on a channel drawn uniformly from --channels:
//   random bytes              0-2000 random bytes
//   fingerprint + garbage     the channel type's 8-byte fingerprint, then 0-2000 random bytes
//   truncated encoding        a well-formed message of the channel's type cut at a random byte
//   bad length field          a well-formed encoding with one string length or array count
//                             overwritten by a huge (2^20 .. 2^31-1) or negative value
//   bad value                 a well-formed, fresh message with NaN/inf in a double, an
//                             out-of-range enum or another value validation must refuse
//   duplicate                 the same well-formed message twice (a pair of datagrams)
//
// Nothing it sends can change a session: every message is addressed to session
// "fuzz" and worker "fuzz-nobody", the well-formed ones other than "bad value"
// carry header.seq 0 (refused by header validation before de-duplication), and
// every datagram is checked with msg::decodeChecked before it is sent: one that
// would decode as a valid message is a bug here (exit 3), never published.
// Same seed, same datagrams, byte for byte (the digest printed at the end).
#include <CLI/CLI.hpp>
#include <fmt/format.h>

#include <chrono>
#include <climits>
#include <cmath>
#include <functional>
#include <limits>
#include <random>
#include <regex>
#include <thread>
#include <vector>

#include "grtc/common/errors.h"
#include "grtc/common/tool_main.h"
#include "grtc/messaging/bus.h"
#include "grtc/messaging/lcm_bus.h"
#include "grtc/messaging/channels.h"

namespace {

using namespace grtc;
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

int32_t readInt32(const Bytes& b, size_t at) {
  return static_cast<int32_t>((uint32_t{b[at]} << 24) | (uint32_t{b[at + 1]} << 16) | (uint32_t{b[at + 2]} << 8) |
                              uint32_t{b[at + 3]});
}
void writeInt32(Bytes& b, size_t at, int32_t v) {
  const auto u = static_cast<uint32_t>(v);
  for (int i = 0; i < 4; ++i) b[at + i] = static_cast<uint8_t>(u >> (24 - 8 * i));
}

double badDouble(Rng& rng) {
  const double values[] = {std::nan(""), std::numeric_limits<double>::infinity(),
                           -std::numeric_limits<double>::infinity(), 1e300};
  return values[rng.below(4)];
}
int8_t badEnum(Rng& rng, int max_valid) {  // valid values are 1..max_valid
  const int8_t values[] = {0, static_cast<int8_t>(max_valid + 1), 127, -1, -128};
  return values[rng.below(5)];
}
std::string word(Rng& rng, const char* prefix) { return fmt::format("{}{}", prefix, rng.below(1000)); }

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

Recipe<gm::scene_t> sceneRecipe() {
  return {[](Rng& rng, gm::scene_t& m) {
            m.scene_id = "fuzz" + std::to_string(rng.below(1u << 30));
            m.name = "fuzz.xml";
            m.mjcf = "<mujoco model=\"fuzz\"/>";
          },
          {[](gm::scene_t& m) { m.scene_id += "x"; }, [](gm::scene_t& m) { m.name += "x"; },
           [](gm::scene_t& m) { m.mjcf += " "; }},
          {[](Rng&, gm::scene_t& m) { m.scene_id.clear(); }, [](Rng&, gm::scene_t& m) { m.mjcf.clear(); }}};
}

Recipe<gm::world_state_t> worldRecipe() {
  return {[](Rng& rng, gm::world_state_t& m) {
            m.scene_id = "fuzz";
            m.state_id = 1 + static_cast<int64_t>(rng.below(1000));
            m.sim_time_s = rng.in(0, 100);
            m.source = "fuzz";
            m.snapshot_size = static_cast<int32_t>(1 + rng.below(60));
            for (int i = 0; i < m.snapshot_size; ++i) m.snapshot.push_back(rng.in(-1, 1));
            for (int i = 0; i < 3; ++i) m.robot_pose[i] = rng.in(-1, 1), m.gripper_pose[i] = rng.in(-1, 1);
            m.num_objects = static_cast<int32_t>(1 + rng.below(5));
            for (int i = 0; i < m.num_objects; ++i) {
              m.object_names.push_back(fmt::format("fuzz_obj_{}", i));
              m.object_poses.push_back({rng.in(0, 2), rng.in(-0.5, 0.5), 0.0});
            }
            m.goal_object = "fuzz_obj_0";
          },
          {[](gm::world_state_t& m) { m.scene_id += "x"; },
           [](gm::world_state_t& m) { ++m.snapshot_size, m.snapshot.push_back(0); },
           [](gm::world_state_t& m) {
             ++m.num_objects, m.object_names.push_back("o"), m.object_poses.push_back({0, 0, 0});
           },
           [](gm::world_state_t& m) { m.object_names[0] += "x"; }},
          {[](Rng& rng, gm::world_state_t& m) { m.sim_time_s = badDouble(rng); },
           [](Rng& rng, gm::world_state_t& m) { m.robot_pose[rng.below(3)] = badDouble(rng); },
           [](Rng& rng, gm::world_state_t& m) { m.snapshot[rng.below(m.snapshot.size())] = badDouble(rng); },
           [](Rng& rng, gm::world_state_t& m) { m.object_poses[0][rng.below(3)] = badDouble(rng); },
           [](Rng&, gm::world_state_t& m) { m.state_id = -1; }}};
}

Recipe<gm::action_t> actionRecipe() {
  using A = gm::action_t;
  return {[](Rng& rng, A& m) {
            m.session_id = "fuzz";
            m.action_id = 1 + static_cast<int64_t>(rng.below(1000));
            m.kind = A::KIND_PUSH;
            m.object = word(rng, "fuzz_obj_");
            m.target_x = rng.in(1.4, 1.8), m.target_y = rng.in(-0.3, 0.3);
            m.guidance_s = rng.in(0, 10);
          },
          {[](A& m) { m.session_id += "x"; }, [](A& m) { m.object += "x"; }},
          {[](Rng& rng, A& m) { m.kind = badEnum(rng, 2); }, [](Rng& rng, A& m) { m.target_x = badDouble(rng); },
           [](Rng& rng, A& m) { m.target_y = badDouble(rng); }, [](Rng& rng, A& m) { m.guidance_s = badDouble(rng); }}};
}

Recipe<gm::plan_request_t> requestRecipe() {
  using R = gm::plan_request_t;
  return {[](Rng& rng, R& m) {
            m.session_id = "fuzz";
            m.request_id = word(rng, "fuzz/0/push/");
            m.worker_id = "fuzz-nobody";
            m.kind = static_cast<int8_t>(1 + rng.below(3));
            m.object = word(rng, "fuzz_obj_");
            m.target_x = rng.in(1.4, 1.8), m.target_y = rng.in(-0.3, 0.3), m.target_radius = 0.1;
            m.scene_id = "fuzz";
            m.start_size = static_cast<int32_t>(1 + rng.below(60));
            for (int i = 0; i < m.start_size; ++i) m.start.push_back(rng.in(-1, 1));
            m.planner = static_cast<int8_t>(1 + rng.below(2));
            m.seed = static_cast<int64_t>(rng.below(1000));
            m.time_limit_s = 1, m.control_duration_s = 1, m.max_linear_mps = 0.1, m.max_angular_rps = 0.1;
            m.goal_bias = 0.5;
            m.try_direct = rng.below(2);
          },
          {[](R& m) { m.request_id += "x"; }, [](R& m) { m.worker_id += "x"; }, [](R& m) { m.object += "x"; },
           [](R& m) { ++m.start_size, m.start.push_back(0); }},
          {[](Rng& rng, R& m) { m.kind = badEnum(rng, 3); }, [](Rng& rng, R& m) { m.planner = badEnum(rng, 2); },
           [](Rng& rng, R& m) { m.target_x = badDouble(rng); }, [](Rng& rng, R& m) { m.time_limit_s = badDouble(rng); },
           [](Rng& rng, R& m) { m.start[rng.below(m.start.size())] = badDouble(rng); },
           [](Rng& rng, R& m) { m.goal_bias = badDouble(rng); }, [](Rng&, R& m) { m.seed = -1; }}};
}

// The plain request's recipe, nested, plus the margins.
Recipe<gm::margined_plan_request_t> marginedRequestRecipe() {
  using M = gm::margined_plan_request_t;
  const Recipe<gm::plan_request_t> inner = requestRecipe();
  Recipe<M> r;
  r.plausible = [inner](Rng& rng, M& m) {
    inner.plausible(rng, m.request);
    m.shelf_clearance_m = rng.in(0, 0.02);
    m.grasp_depth_margin_m = rng.in(0, 0.01), m.grasp_lateral_margin_m = rng.in(0, 0.004);
  };
  for (const auto& g : inner.grow) r.grow.push_back([g](M& m) { g(m.request); });
  for (const auto& s : inner.spoil) r.spoil.push_back([s](Rng& rng, M& m) { s(rng, m.request); });
  r.spoil.push_back([](Rng& rng, M& m) { m.shelf_clearance_m = badDouble(rng); });
  r.spoil.push_back([](Rng& rng, M& m) { m.grasp_depth_margin_m = badDouble(rng); });
  r.spoil.push_back([](Rng&, M& m) { m.grasp_lateral_margin_m = -0.01; });
  return r;
}

Recipe<gm::plan_progress_t> progressRecipe() {
  using P = gm::plan_progress_t;
  return {[](Rng& rng, P& m) {
            m.session_id = "fuzz", m.request_id = word(rng, "fuzz/0/push/"), m.worker_id = "fuzz-nobody";
            m.elapsed_s = rng.in(0, 10), m.budget_s = 10;
            m.propagations = static_cast<int64_t>(rng.below(10000)), m.tree_motions = m.propagations / 2;
          },
          {[](P& m) { m.request_id += "x"; }, [](P& m) { m.worker_id += "x"; }},
          {[](Rng& rng, P& m) { m.elapsed_s = badDouble(rng); }, [](Rng& rng, P& m) { m.budget_s = badDouble(rng); },
           [](Rng&, P& m) { m.propagations = -5; }}};
}

Recipe<gm::plan_result_t> resultRecipe() {
  using P = gm::plan_result_t;
  return {[](Rng& rng, P& m) {
            m.session_id = "fuzz", m.request_id = word(rng, "fuzz/0/push/"), m.worker_id = "fuzz-nobody";
            m.success = false;  // a success needs a final state: keep it plainly a failure
            m.failure_reason = "fuzz";
            m.planning_time_s = rng.in(0, 10);
            m.seed = static_cast<int64_t>(rng.below(1000));
            m.closest_goal_distance = -1;
            m.num_controls = static_cast<int32_t>(1 + rng.below(20));
            randomControls(rng, m.num_controls, m.controls, m.durations_s);
            m.final_size = 0;
          },
          {[](P& m) { m.request_id += "x"; }, [](P& m) { m.failure_reason += "x"; },
           [](P& m) { ++m.num_controls, m.controls.push_back({0, 0, 0}), m.durations_s.push_back(1); },
           [](P& m) { ++m.final_size, m.final_state.push_back(0); }},
          {[](Rng& rng, P& m) { m.planning_time_s = badDouble(rng); },
           [](Rng& rng, P& m) { m.controls[rng.below(m.controls.size())][rng.below(3)] = badDouble(rng); },
           [](Rng& rng, P& m) { m.durations_s[rng.below(m.durations_s.size())] = badDouble(rng); },
           [](Rng& rng, P& m) { m.closest_goal_distance = badDouble(rng); }}};
}

Recipe<gm::plan_cancel_t> cancelRecipe() {
  using C = gm::plan_cancel_t;
  return {[](Rng& rng, C& m) {
            m.session_id = "fuzz", m.request_id = word(rng, "fuzz/0/push/"), m.worker_id = "fuzz-nobody";
            m.reason = "fuzz";
          },
          {[](C& m) { m.request_id += "x"; }, [](C& m) { m.reason += "x"; }},
          {[](Rng&, C& m) { m.request_id.clear(); }, [](Rng&, C& m) { m.worker_id.assign(300, 'w'); }}};
}

Recipe<gm::action_outcome_t> outcomeRecipe() {
  using O = gm::action_outcome_t;
  return {[](Rng& rng, O& m) {
            m.session_id = "fuzz", m.action_index = static_cast<int32_t>(rng.below(20));
            m.action = "push obj_1 to (1.5, 0.0)", m.object = "obj_1";
            m.target_x = rng.in(1.2, 1.8), m.target_y = rng.in(-0.3, 0.3);
            m.success = false, m.failed_phase = "push", m.reason = "fuzz";
          },
          {[](O& m) { m.action += "x"; }, [](O& m) { m.reason += "x"; }},
          {[](Rng&, O& m) { m.session_id.clear(); }, [](Rng&, O& m) { m.action_index = -1; },
           [](Rng&, O& m) { m.target_x = std::numeric_limits<double>::quiet_NaN(); }}};
}

Recipe<gm::worker_heartbeat_t> heartbeatRecipe() {
  using H = gm::worker_heartbeat_t;
  return {[](Rng& rng, H& m) {
            m.worker_id = "fuzz-nobody", m.host = "fuzz", m.pid = static_cast<int32_t>(1 + rng.below(30000));
            m.busy = false, m.requests_done = static_cast<int64_t>(rng.below(100));
          },
          {[](H& m) { m.worker_id += "x"; }, [](H& m) { m.host += "x"; }},
          {[](Rng&, H& m) { m.pid = -1; }, [](Rng&, H& m) { m.busy = true, m.request_id.clear(); },
           [](Rng&, H& m) { m.bad_messages = -1; }}};
}

Recipe<gm::exec_request_t> execRequestRecipe() {
  using E = gm::exec_request_t;
  return {[](Rng& rng, E& m) {
            m.session_id = "fuzz", m.exec_id = word(rng, "fuzz-exec-"), m.label = "fuzz";
            m.start_state_id = 1 + static_cast<int64_t>(rng.below(1000));
            m.num_controls = static_cast<int32_t>(1 + rng.below(20));
            randomControls(rng, m.num_controls, m.controls, m.durations_s);
          },
          {[](E& m) { m.exec_id += "x"; }, [](E& m) { m.label += "x"; },
           [](E& m) { ++m.num_controls, m.controls.push_back({0, 0, 0}), m.durations_s.push_back(1); }},
          {[](Rng& rng, E& m) { m.controls[rng.below(m.controls.size())][rng.below(3)] = badDouble(rng); },
           [](Rng& rng, E& m) { m.durations_s[rng.below(m.durations_s.size())] = badDouble(rng); },
           [](Rng&, E& m) { m.durations_s[0] = -1; }}};
}

Recipe<gm::exec_status_t> execStatusRecipe() {
  using S = gm::exec_status_t;
  return {[](Rng& rng, S& m) {
            m.session_id = "fuzz", m.exec_id = word(rng, "fuzz-exec-"), m.state = S::STATE_RUNNING;
            m.controls_total = static_cast<int32_t>(1 + rng.below(20)), m.controls_done = 0;
          },
          {[](S& m) { m.exec_id += "x"; }, [](S& m) { m.reason += "x"; }},
          {[](Rng& rng, S& m) { m.state = badEnum(rng, 4); },
           [](Rng&, S& m) { m.controls_done = m.controls_total + 1; }}};
}

Recipe<gm::observed_state_t> observedRecipe() {
  using O = gm::observed_state_t;
  return {[](Rng& rng, O& m) {
            m.scene_id = "fuzz", m.based_on_state_id = 1 + static_cast<int64_t>(rng.below(100));
            m.observation_id = 1 + static_cast<int64_t>(rng.below(100)), m.observed_utime = 1;
            m.robot_pose[0] = rng.in(0, 1), m.robot_pose[1] = rng.in(-0.5, 0.5), m.robot_pose[2] = 0;
            m.num_objects = 1, m.object_names = {"obj_1"}, m.object_poses = {{1.5, 0, 0.05, 1, 0, 0, 0}};
          },
          {[](O& m) { m.exec_id += "x"; }, [](O& m) { ++m.num_objects, m.object_names.push_back("obj_2"), m.object_poses.push_back({1.4, 0.1, 0.05, 1, 0, 0, 0}); }},
          {[](Rng& rng, O& m) { m.robot_pose[rng.below(3)] = badDouble(rng); },
           [](Rng&, O& m) { m.object_poses[0][3] = 2.0; },  // not a unit quaternion
           [](Rng&, O& m) { m.observed_utime = -1; }}};
}

// Every estop the fuzzer sends is spoiled or has seq 0: a valid ENGAGE would
// halt a robot mid-test.
Recipe<gm::estop_t> estopRecipe() {
  using E = gm::estop_t;
  return {[](Rng&, E& m) { m.command = E::COMMAND_RESET, m.reason = "fuzz"; },
          {[](E& m) { m.reason += "x"; }},
          {[](Rng& rng, E& m) { m.command = badEnum(rng, 2); }, [](Rng&, E& m) { m.reason.assign(3000, 'r'); }}};
}

Recipe<gm::bridge_status_t> bridgeStatusRecipe() {
  using B = gm::bridge_status_t;
  return {[](Rng& rng, B& m) {
            m.backend = "fuzz", m.state = B::STATE_IDLE, m.controls_total = static_cast<int32_t>(rng.below(20));
          },
          {[](B& m) { m.last_refusal += "x"; }},
          {[](Rng& rng, B& m) { m.state = badEnum(rng, 3); }, [](Rng& rng, B& m) { m.twist[0] = badDouble(rng); },
           [](Rng&, B& m) { m.controls_done = m.controls_total + 1; }}};
}

Recipe<gm::session_status_t> sessionRecipe() {
  using S = gm::session_status_t;
  return {[](Rng& rng, S& m) {
            m.session_id = "fuzz", m.scene_id = "fuzz", m.state = "waiting", m.source = "fuzz";
            m.session_budget_s = 300, m.session_elapsed_s = rng.in(0, 300);
            m.num_active = static_cast<int32_t>(rng.below(3));
            for (int i = 0; i < m.num_active; ++i)
              m.active_requests.push_back(word(rng, "fuzz/0/push/")), m.active_workers.push_back("fuzz-nobody");
          },
          {[](S& m) { m.state += "x"; }, [](S& m) { m.action += "x"; },
           [](S& m) { ++m.num_active, m.active_requests.push_back("r"), m.active_workers.push_back("w"); }},
          {[](Rng& rng, S& m) { m.phase_elapsed_s = badDouble(rng); },
           [](Rng& rng, S& m) { m.session_budget_s = badDouble(rng); },
           [](Rng&, S& m) { m.successful_actions = m.proposed_actions + 1; }}};
}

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

enum Kind { kRandomBytes, kFingerprint, kTruncated, kBadLength, kBadValue, kDuplicate, kKinds };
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

struct Options {
  std::string url;
  long long count = 1000;
  uint64_t seed = 1;
  double rate_hz = 2000;
  std::string channels;
};

int run(const Options& opt) {
  if (opt.count < 0) throw InputError(fmt::format("--count: must not be negative, got {}", opt.count));
  requirePositive(opt.rate_hz, "--rate");
  std::vector<ChannelFuzzer> channels = selectChannels(opt.channels);
  const std::string url = msg::resolveUrl(opt.url);
  msg::Bus bus(msg::connect(url), msg::instanceId("fuzz"));

  Rng rng(opt.seed);
  // Headers: fixed sender and times (reproducible); seq 0 unless a message is meant to be fresh.
  const std::string sender = fmt::format("fuzz-seed-{}", opt.seed);
  const int64_t utime0 = 1700000000000000;
  int64_t fresh_seq = 0;
  long long sent[kKinds] = {}, refused = 0, total = 0;
  uint64_t digest = 14695981039346656037ull;
  const auto t0 = std::chrono::steady_clock::now();

  auto publish = [&](Kind kind, const ChannelFuzzer& c, const Bytes& b) {
    std::string why;
    // A bad length field is malformed by construction (it is negative or
    // larger than the datagram), and decoding it here could crash this
    // process the way it may crash a receiver (lcmtypes/README.md).
    if (kind != kBadLength && c.check(b, why) == msg::DecodeStatus::kOk)
      throw std::logic_error(fmt::format("a {} datagram for {} would be accepted as valid", kKindNames[kind], c.channel));
    for (unsigned char x : c.channel + '\n') digest = (digest ^ x) * 1099511628211ull;
    for (uint8_t x : b) digest = (digest ^ x) * 1099511628211ull;
    std::this_thread::sleep_until(t0 + std::chrono::duration<double>(static_cast<double>(total) / opt.rate_hz));
    if (!bus.publishRaw(c.channel, b.data(), b.size())) ++refused;
    ++sent[kind], ++total;
  };

  while (total < opt.count) {
    const ChannelFuzzer& c = rng.pick(channels);
    const auto kind = static_cast<Kind>(rng.below(kKinds));
    const gm::header_t stale{sender, 0, utime0 + total};
    switch (kind) {
      case kRandomBytes: publish(kind, c, randomBytes(rng, rng.below(2001))); break;
      case kFingerprint: {
        Bytes b = randomBytes(rng, 8 + rng.below(2001));
        for (int i = 0; i < 8; ++i) b[i] = static_cast<uint8_t>(static_cast<uint64_t>(c.fingerprint) >> (56 - 8 * i));
        publish(kind, c, b);
        break;
      }
      case kTruncated: {
        Bytes b = c.plausible(rng, stale);
        b.resize(rng.below(b.size()));
        publish(kind, c, b);
        break;
      }
      case kBadLength: {
        auto [b, at] = c.withLengthField(rng, stale);
        const int32_t length = badLength(rng);
        if (length >= 0 && static_cast<size_t>(length) <= b.size())
          throw std::logic_error(fmt::format("length {} fits a {}-byte datagram", length, b.size()));
        writeInt32(b, at, length);
        publish(kind, c, b);
        break;
      }
      case kBadValue: publish(kind, c, c.spoiled(rng, {sender, ++fresh_seq, utime0 + total})); break;
      case kDuplicate: {
        const Bytes b = c.plausible(rng, stale);
        publish(kind, c, b);
        if (total < opt.count) publish(kind, c, b);
        break;
      }
      case kKinds: break;
    }
  }
  const double elapsed = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  fmt::print("grtc-bus-fuzz: {} datagrams on {} channels, {} (seed {}), in {:.2f} s{}\n", total, channels.size(), url,
             opt.seed, elapsed, refused ? fmt::format(", {} refused by LCM", refused) : "");
  for (int k = 0; k < kKinds; ++k) fmt::print("  {:>6}  {}\n", sent[k], kKindNames[k]);
  fmt::print("  digest {:016x} (same seed and options, same datagrams)\n", digest);
  return kExitOk;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{
      "grtc-bus-fuzz: publish hostile datagrams on the GRTC channels (random bytes, right fingerprint and\n"
      "garbage, truncated encodings, huge or negative length fields, NaN/inf/out-of-range values,\n"
      "duplicates). None of them is a valid fresh message: every process should count and drop\n"
      "them and keep running. Seeded: the same seed sends the same datagrams.\n"
      "Exit codes: 0 sent, 2 bad input (a flag, no bus at the url), 3 internal error."};
  Options opt;
  app.add_option("--lcm-url", opt.url, "LCM url (default: $LCM_DEFAULT_URL, else the project's udpm://239.255.76.91:7691?ttl=0)");
  app.add_option("--count", opt.count, "datagrams to send")->capture_default_str();
  app.add_option("--seed", opt.seed, "random seed")->capture_default_str();
  app.add_option("--rate", opt.rate_hz, "datagrams per second")->capture_default_str();
  app.add_option("--channels", opt.channels,
                 "comma-separated regular expressions matching whole channel names (default: every GRTC channel)");
  return runTool("grtc-bus-fuzz", app, argc, argv, [&] { return run(opt); });
}
