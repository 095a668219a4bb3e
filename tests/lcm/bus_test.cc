// The typed bus on one in-memory bus (MemoryBus): headers filled on
// publish; every hostile datagram dropped, counted in its category, never
// handed to a handler; a handler refusing a message (InputError) does not
// stop later messages, a handler failing otherwise surfaces to the caller.
// Also the field checks of plan_request_t.
#include <gtest/gtest.h>
#include <sys/resource.h>

#include <chrono>
#include <climits>
#include <cmath>
#include <limits>
#include <memory>
#include <vector>

#include "grtc/messaging/bus.h"
#include "grtc/messaging/channels.h"
#include "grtc/messaging/memory_bus.h"
#include "grtc/messaging/validate.h"

namespace grtc::msg {
namespace {

using Bytes = std::vector<uint8_t>;
constexpr const char* kChannel = "GRTC_TEST_RESULT";

template <class T>
Bytes encodeChecked(const T& m) {
  Bytes b(static_cast<size_t>(m.getEncodedSize()));
  EXPECT_EQ(m.encode(b.data(), 0, static_cast<int>(b.size())), static_cast<int>(b.size()));
  return b;
}

void writeInt32(Bytes& b, size_t at, int32_t v) {
  const auto u = static_cast<uint32_t>(v);
  for (int i = 0; i < 4; ++i) b[at + i] = static_cast<uint8_t>(u >> (24 - 8 * i));
}

/// The offset of the int32 length field that `grow` increments by one: the
/// first byte where the two encodings differ is that field's last byte.
template <class T, class Grow>
size_t lengthFieldOffset(const T& m, Grow grow) {
  T bigger = m;
  grow(bigger);
  const Bytes a = encodeChecked(m), b = encodeChecked(bigger);
  size_t d = 0;
  while (d < a.size() && a[d] == b[d]) ++d;
  EXPECT_GE(d, 3u);
  return d - 3;
}

grtc_msgs::header_t header(int64_t seq) { return {"test-sender", seq, nowUtime()}; }

/// A valid failed result with `n` controls (seq given).
grtc_msgs::plan_result_t result(int64_t seq, int n = 3) {
  grtc_msgs::plan_result_t m{};
  m.header = header(seq);
  m.session_id = "s1";
  m.request_id = "s1/0/reach/1";
  m.worker_id = "worker-a";
  m.failure_reason = "timeout";
  m.planning_time_s = 1.5;
  m.seed = 7;
  m.closest_goal_distance = -1;
  m.num_controls = n;
  for (int i = 0; i < n; ++i) m.controls.push_back({0.01 * i, -0.02, 0.0}), m.durations_s.push_back(1.0);
  m.final_size = 0;
  return m;
}

/// A valid reach request.
grtc_msgs::plan_request_t request() {
  grtc_msgs::plan_request_t m{};
  m.header = header(1);
  m.session_id = "s1";
  m.request_id = "s1/0/reach/1";
  m.worker_id = "worker-a";
  m.kind = grtc_msgs::plan_request_t::KIND_REACH;
  m.target_radius = 0.1;
  m.scene_id = "0123456789abcdef";
  m.start_size = 4;
  m.start = {0, 0.1, 0.2, 0.3};
  m.planner = grtc_msgs::plan_request_t::PLANNER_KPIECE;
  m.seed = 1;
  m.time_limit_s = 30;
  m.control_duration_s = 1;
  m.max_linear_mps = 0.05;
  m.max_angular_rps = 0.05;
  m.goal_bias = 0.1;
  m.try_direct = true;
  return m;
}

long maxRssKb() {
  rusage u{};
  getrusage(RUSAGE_SELF, &u);
  return u.ru_maxrss;
}

class BusTest : public ::testing::Test {
 protected:
  void SetUp() override {
    lcm_ = std::make_shared<MemoryBus>();
    sender_ = std::make_unique<Bus>(lcm_, "test-sender");
    receiver_ = std::make_unique<Bus>(lcm_, "test-receiver");
    sub_ = receiver_->subscribe<grtc_msgs::plan_result_t>(kChannel, [this](const grtc_msgs::plan_result_t& m) {
      received_.push_back(m);
    });
  }
  /// Dispatches everything queued.
  void drain() {
    lcm_->handleAll();
  }
  ChannelCounts counts() { return receiver_->counts()[kChannel]; }
  /// Publishes raw bytes and dispatches them.
  void sendRaw(const Bytes& b) {
    ASSERT_TRUE(sender_->publishRaw(kChannel, b.data(), b.size()));
    drain();
  }

  std::shared_ptr<MemoryBus> lcm_;
  std::unique_ptr<Bus> sender_, receiver_;
  Subscription sub_;
  std::vector<grtc_msgs::plan_result_t> received_;
};

TEST_F(BusTest, TypedMessageRoundTripsWithItsHeaderFilled) {
  const int64_t before = nowUtime();
  for (int i = 0; i < 3; ++i) {
    grtc_msgs::plan_result_t m = result(0, i + 1);
    m.header = {};
    ASSERT_TRUE(sender_->publish(kChannel, m));
  }
  drain();
  const int64_t after = nowUtime();
  ASSERT_EQ(received_.size(), 3u);
  for (size_t i = 0; i < received_.size(); ++i) {
    EXPECT_EQ(received_[i].header.sender_id, "test-sender");
    EXPECT_EQ(received_[i].header.seq, static_cast<int64_t>(i + 1));
    EXPECT_GE(received_[i].header.utime, before);
    EXPECT_LE(received_[i].header.utime, after);
    EXPECT_EQ(received_[i].num_controls, static_cast<int32_t>(i + 1));
    EXPECT_EQ(received_[i].request_id, "s1/0/reach/1");
  }
  EXPECT_EQ(counts().accepted, 3);
  EXPECT_EQ(counts().bad(), 0);
  EXPECT_GT(counts().bytes, 0);
}

TEST_F(BusTest, ShortDatagramIsMalformed) {
  sendRaw({1, 2, 3, 4, 5});
  sendRaw({});
  EXPECT_EQ(counts().malformed, 2);
  EXPECT_TRUE(received_.empty());
}

TEST_F(BusTest, WrongFingerprintIsMalformed) {
  grtc_msgs::plan_cancel_t cancel{};
  cancel.header = header(1);
  cancel.request_id = "r";
  sendRaw(encodeChecked(cancel));
  EXPECT_EQ(counts().malformed, 1);
  EXPECT_EQ(counts().accepted, 0);
  EXPECT_TRUE(received_.empty());
}

TEST_F(BusTest, TruncatedEncodingIsMalformed) {
  const Bytes full = encodeChecked(result(1));
  for (size_t cut : {size_t{8}, size_t{9}, full.size() / 2, full.size() - 1}) sendRaw(Bytes(full.begin(), full.begin() + cut));
  Bytes longer = full;
  longer.push_back(0);  // trailing bytes
  sendRaw(longer);
  EXPECT_EQ(counts().malformed, 5);
  EXPECT_TRUE(received_.empty());
}

TEST_F(BusTest, HugeArrayLengthIsRejectedQuicklyWithoutAllocating) {
  const grtc_msgs::plan_result_t m = result(1);
  const size_t at = lengthFieldOffset(m, [](grtc_msgs::plan_result_t& r) {
    ++r.num_controls, r.controls.push_back({0, 0, 0}), r.durations_s.push_back(1);
  });
  Bytes b = encodeChecked(m);
  writeInt32(b, at, 0x7fffffff);

  // The hardened decoder refuses before resizing: no exception (an unhardened
  // one throws bad_alloc or allocates gigabytes), no memory, no time.
  const long rss_before = maxRssKb();
  const auto t0 = std::chrono::steady_clock::now();
  grtc_msgs::plan_result_t back;
  int used = 0;
  EXPECT_NO_THROW(used = back.decode(b.data(), 0, static_cast<int>(b.size())));
  EXPECT_LT(used, 0);
  sendRaw(b);
  EXPECT_LT(std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count(), 0.5);
  EXPECT_LT(maxRssKb() - rss_before, 64 * 1024);
  EXPECT_EQ(counts().malformed, 1);
  EXPECT_TRUE(received_.empty());
}

TEST_F(BusTest, NegativeLengthsAreMalformed) {
  const grtc_msgs::plan_result_t m = result(1);
  const Bytes good = encodeChecked(m);
  const size_t controls_at = lengthFieldOffset(m, [](grtc_msgs::plan_result_t& r) {
    ++r.num_controls, r.controls.push_back({0, 0, 0}), r.durations_s.push_back(1);
  });
  const size_t reason_at = lengthFieldOffset(m, [](grtc_msgs::plan_result_t& r) { r.failure_reason += "x"; });
  for (int32_t v : {-1, -1000, INT_MIN}) {
    Bytes b = good;
    writeInt32(b, controls_at, v);
    sendRaw(b);
  }
  for (int32_t v : {-1, -5, 0}) {  // string lengths count the terminating NUL: 0 is malformed too
    Bytes b = good;
    writeInt32(b, reason_at, v);
    sendRaw(b);
  }
  EXPECT_EQ(counts().malformed, 6);
  EXPECT_TRUE(received_.empty());
}

// LCM 1.3.1's string decoder computes `length - 1` in int32: for INT_MIN that
// wraps to 2^31-1 and std::string::assign reads 2 GB past the datagram (a
// crash). cmake/harden_lcm_decoders.cmake bounds array lengths, not yet string
// lengths; enable this test once it does.
TEST_F(BusTest, StringLengthMinIntIsMalformed) {
  const grtc_msgs::plan_result_t m = result(1);
  Bytes b = encodeChecked(m);
  writeInt32(b, lengthFieldOffset(m, [](grtc_msgs::plan_result_t& r) { r.failure_reason += "x"; }), INT_MIN);
  sendRaw(b);
  writeInt32(b, 8, INT_MIN);  // header.sender_id
  sendRaw(b);
  EXPECT_EQ(counts().malformed, 2);
  EXPECT_TRUE(received_.empty());
}

TEST_F(BusTest, NonFiniteFieldIsInvalid) {
  const double inf = std::numeric_limits<double>::infinity();
  for (double bad : {std::nan(""), inf, -inf}) {
    grtc_msgs::plan_result_t m = result(1);
    m.planning_time_s = bad;
    sendRaw(encodeChecked(m));
    m = result(2);
    m.controls[1][2] = bad;
    sendRaw(encodeChecked(m));
  }
  EXPECT_EQ(counts().invalid, 6);
  EXPECT_EQ(counts().malformed, 0);
  EXPECT_TRUE(received_.empty());
}

TEST_F(BusTest, RepeatedOrOlderSeqIsDuplicate) {
  grtc_msgs::plan_result_t first = result(5);
  const Bytes first_bytes = encodeChecked(first);
  sendRaw(first_bytes);
  sendRaw(first_bytes);  // the same datagram again
  grtc_msgs::plan_result_t older = result(4);
  older.header.utime = first.header.utime - 1000;  // published before the first: a late arrival
  sendRaw(encodeChecked(older));
  sendRaw(encodeChecked(result(0)));  // seq 0 fails header validation first
  grtc_msgs::plan_result_t next = result(6);
  next.header.utime = first.header.utime + 1000;
  sendRaw(encodeChecked(next));
  EXPECT_EQ(counts().accepted, 2);
  EXPECT_EQ(counts().duplicate, 2);
  EXPECT_EQ(counts().invalid, 1);
  ASSERT_EQ(received_.size(), 2u);
  EXPECT_EQ(received_[0].header.seq, 5);
  EXPECT_EQ(received_[1].header.seq, 6);
}

TEST_F(BusTest, RestartedSenderIsHeardAgain) {
  grtc_msgs::plan_result_t before = result(40);
  sendRaw(encodeChecked(before));
  // Same sender id, seq back at 1, published later: the process restarted.
  grtc_msgs::plan_result_t restarted = result(1);
  restarted.header.utime = before.header.utime + 1000000;
  sendRaw(encodeChecked(restarted));
  EXPECT_EQ(counts().accepted, 2);
  EXPECT_EQ(counts().duplicate, 0);
}

TEST_F(BusTest, RefusingHandlerIsCountedAsRejectedAndLaterMessagesArrive) {
  int calls = 0;
  const char* channel = "GRTC_TEST_THROWS";
  const Subscription sub = receiver_->subscribe<grtc_msgs::plan_result_t>(channel, [&](const grtc_msgs::plan_result_t& m) {
    ++calls;
    if (m.header.seq == 1) throw InputError("handler refused it");
  });
  for (int64_t seq = 1; seq <= 3; ++seq) {
    const Bytes b = encodeChecked(result(seq));
    ASSERT_TRUE(sender_->publishRaw(channel, b.data(), b.size()));
  }
  drain();
  EXPECT_EQ(calls, 3);
  EXPECT_EQ(receiver_->counts()[channel].rejected, 1);
  EXPECT_EQ(receiver_->counts()[channel].accepted, 3);
  EXPECT_EQ(receiver_->badMessages(), 1);
}

TEST_F(BusTest, FloodOfGarbageLeavesTheBusWorking) {
  uint64_t x = 12345;
  for (int i = 0; i < 500; ++i) {
    Bytes b(static_cast<size_t>(i * 7 % 900));
    for (auto& v : b) {
      x = x * 6364136223846793005ull + 1442695040888963407ull;
      v = static_cast<uint8_t>(x >> 56);
    }
    if (i % 2 && b.size() >= 8) {  // with the right fingerprint
      const Bytes good = encodeChecked(result(1));
      std::copy(good.begin(), good.begin() + 8, b.begin());
    }
    ASSERT_TRUE(sender_->publishRaw(kChannel, b.data(), b.size()));
  }
  drain();
  EXPECT_EQ(counts().malformed + counts().invalid, 500);
  sendRaw(encodeChecked(result(1)));
  EXPECT_EQ(received_.size(), 1u);
}

TEST(ProblemIn, AcceptsAValidRequest) { EXPECT_EQ(problemIn(request()), ""); }

TEST(ProblemIn, NamesTheBadFieldOfAPlanRequest) {
  using R = grtc_msgs::plan_request_t;
  struct Case {
    const char* field;
    void (*spoil)(R&);
  };
  const Case cases[] = {
      {"header.seq", [](R& m) { m.header.seq = 0; }},
      {"header.sender_id", [](R& m) { m.header.sender_id.clear(); }},
      {"request_id", [](R& m) { m.request_id.clear(); }},
      {"kind", [](R& m) { m.kind = 0; }},
      {"kind", [](R& m) { m.kind = 4; }},
      {"object", [](R& m) { m.kind = R::KIND_PUSH, m.object.clear(); }},
      {"target_x", [](R& m) { m.target_x = std::nan(""); }},
      {"start", [](R& m) { m.start[2] = INFINITY; }},
      {"start_size", [](R& m) { m.start_size = 0, m.start.clear(); }},
      {"planner", [](R& m) { m.planner = 3; }},
      {"seed", [](R& m) { m.seed = -1; }},
      {"seed", [](R& m) { m.seed = 1LL << 32; }},
      {"time_limit_s", [](R& m) { m.time_limit_s = std::nan(""); }},
      {"time_limit_s", [](R& m) { m.time_limit_s = 0; }},
      {"goal_bias", [](R& m) { m.goal_bias = 1.5; }},
      {"max_linear_mps", [](R& m) { m.max_linear_mps = -0.1; }},
      {"worker_id", [](R& m) { m.worker_id.assign(500, 'w'); }},
  };
  for (const Case& c : cases) {
    R m = request();
    c.spoil(m);
    const std::string why = problemIn(m);
    EXPECT_NE(why.find(c.field), std::string::npos) << c.field << ": '" << why << "'";
  }
}

TEST(ProblemIn, MarginedRequestChecksItsRequestAndItsMargins) {
  grtc_msgs::margined_plan_request_t m;
  m.request = request();
  m.header = m.request.header;
  m.request.header = {};  // not used: the nested request is checked with the outer header
  m.shelf_clearance_m = 0.01, m.grasp_depth_margin_m = 0.008, m.grasp_lateral_margin_m = 0.003;
  EXPECT_EQ(problemIn(m), "");
  grtc_msgs::margined_plan_request_t bad = m;
  bad.request.kind = 0;
  EXPECT_EQ(problemIn(bad).rfind("request.kind", 0), 0u) << problemIn(bad);
  bad = m;
  bad.header.seq = 0;
  EXPECT_NE(problemIn(bad).find("header.seq"), std::string::npos) << problemIn(bad);
  bad = m;
  bad.shelf_clearance_m = 0.06;
  EXPECT_NE(problemIn(bad).find("shelf_clearance_m"), std::string::npos) << problemIn(bad);
  bad = m;
  bad.grasp_depth_margin_m = std::nan("");
  EXPECT_NE(problemIn(bad).find("grasp_depth_margin_m"), std::string::npos) << problemIn(bad);
  bad = m;
  bad.grasp_lateral_margin_m = -0.001;
  EXPECT_NE(problemIn(bad).find("grasp_lateral_margin_m"), std::string::npos) << problemIn(bad);
}

grtc_msgs::action_t pushAction() {
  grtc_msgs::action_t m{};
  m.header = header(1);
  m.session_id = "s1";
  m.action_id = 1;
  m.kind = grtc_msgs::action_t::KIND_PUSH;
  m.object = "obj_2";
  m.target_x = 1.487, m.target_y = -0.148;
  m.target_radius = 0.1;
  return m;
}

TEST(ProblemIn, AnActionsTargetRadiusIsBoundedAndAReachHasNone) {
  grtc_msgs::action_t m = pushAction();
  EXPECT_EQ(problemIn(m), "");
  for (double ok : {0.02, 0.15, 0.3}) {
    m.target_radius = ok;
    EXPECT_EQ(problemIn(m), "") << ok;
  }
  m.target_radius = 0.0;  // a push without a disc: what an old sender would mean
  EXPECT_EQ(problemIn(m), "target_radius: 0 m not in 0.02..0.3 m");
  m.target_radius = 0.5;
  EXPECT_EQ(problemIn(m), "target_radius: 0.5 m not in 0.02..0.3 m");
  m.target_radius = std::nan("");
  EXPECT_EQ(problemIn(m).rfind("target_radius:", 0), 0u) << problemIn(m);
  m.target_radius = -0.1;
  EXPECT_EQ(problemIn(m).rfind("target_radius:", 0), 0u) << problemIn(m);
  grtc_msgs::action_t reach = pushAction();
  reach.kind = grtc_msgs::action_t::KIND_REACH;
  reach.object.clear();
  reach.target_radius = 0;
  EXPECT_EQ(problemIn(reach), "");
  reach.target_radius = 0.1;
  EXPECT_EQ(problemIn(reach), "target_radius: 0.1 m, a reach has none (0)");
}

}  // namespace
}  // namespace grtc::msg
