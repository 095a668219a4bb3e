// The fuzzer library: seeded (same seed, same datagrams), every kind drawn,
// and not one of its datagrams accepted by a typed bus listening on every
// GRTC channel (each is counted malformed, invalid or duplicate); a bad
// --channels spec is one InputError naming it.
#include <gtest/gtest.h>

#include <map>
#include <string>
#include <vector>

#include "grtc/common/errors.h"
#include "grtc/fuzz/bus_fuzzer.h"
#include "grtc/messaging/bus.h"
#include "grtc/messaging/channels.h"
#include "grtc/messaging/memory_bus.h"

namespace grtc::fuzz {
namespace {

namespace ch = msg::channel;

TEST(BusFuzzer, SameSeedSameDatagrams) {
  BusFuzzer a(7), b(7), c(8);
  for (int i = 0; i < 500; ++i) {
    const Datagram da = a.next(), db = b.next();
    ASSERT_EQ(da.channel, db.channel) << i;
    ASSERT_EQ(da.bytes, db.bytes) << i;
    c.next();
  }
  EXPECT_EQ(a.digest(), b.digest());
  EXPECT_NE(a.digest(), c.digest());
  for (int k = 0; k < kKinds; ++k) EXPECT_GT(a.made(static_cast<Kind>(k)), 20) << kindName(static_cast<Kind>(k));
  EXPECT_EQ(a.channelCount(), 17u);
}

template <class T>
msg::Subscription listen(msg::Bus& bus, const char* channel, int& accepted) {
  return bus.subscribe<T>(channel, [&accepted](const T&) { ++accepted; });
}

TEST(BusFuzzer, NothingItMakesIsAccepted) {
  auto raw = std::make_shared<msg::MemoryBus>();
  msg::Bus fuzz_bus(raw, "fuzz"), node(raw, "node");
  int accepted = 0;
  std::vector<msg::Subscription> subs;
  subs.push_back(listen<grtc_msgs::scene_t>(node, ch::kScene, accepted));
  subs.push_back(listen<grtc_msgs::world_state_t>(node, ch::kWorldState, accepted));
  subs.push_back(listen<grtc_msgs::action_t>(node, ch::kAction, accepted));
  subs.push_back(listen<grtc_msgs::action_t>(node, ch::kSuggestion, accepted));
  subs.push_back(listen<grtc_msgs::plan_request_t>(node, ch::kPlanRequest, accepted));
  subs.push_back(listen<grtc_msgs::margined_plan_request_t>(node, ch::kPlanRequestMargined, accepted));
  subs.push_back(listen<grtc_msgs::plan_progress_t>(node, ch::kPlanProgress, accepted));
  subs.push_back(listen<grtc_msgs::plan_result_t>(node, ch::kPlanResult, accepted));
  subs.push_back(listen<grtc_msgs::plan_cancel_t>(node, ch::kPlanCancel, accepted));
  subs.push_back(listen<grtc_msgs::worker_heartbeat_t>(node, ch::kWorkerHeartbeat, accepted));
  subs.push_back(listen<grtc_msgs::exec_request_t>(node, ch::kExecRequest, accepted));
  subs.push_back(listen<grtc_msgs::exec_status_t>(node, ch::kExecStatus, accepted));
  subs.push_back(listen<grtc_msgs::session_status_t>(node, ch::kSessionStatus, accepted));
  subs.push_back(listen<grtc_msgs::action_outcome_t>(node, ch::kActionOutcome, accepted));
  subs.push_back(listen<grtc_msgs::observed_state_t>(node, ch::kObservedState, accepted));
  subs.push_back(listen<grtc_msgs::estop_t>(node, ch::kEstop, accepted));
  subs.push_back(listen<grtc_msgs::bridge_status_t>(node, ch::kBridgeStatus, accepted));
  BusFuzzer fuzzer(3);
  constexpr int kCount = 3000;
  for (int i = 0; i < kCount; ++i) {
    const Datagram d = fuzzer.next();
    fuzz_bus.publishRaw(d.channel, d.bytes.data(), d.bytes.size());
  }
  EXPECT_EQ(raw->handleAll(), kCount);
  EXPECT_EQ(accepted, 0) << node.countsSummary();
  long long dropped = 0;
  for (const auto& [channel, c] : node.counts()) dropped += c.malformed + c.invalid + c.duplicate + c.rejected;
  EXPECT_EQ(dropped, kCount) << node.countsSummary();
  EXPECT_GT(node.counts()[ch::kExecRequest].malformed, 0);
}

TEST(BusFuzzer, ChannelSpecChoosesAndRefuses) {
  BusFuzzer only(1, "GRTC_ESTOP,GRTC_EXEC_.*");
  EXPECT_EQ(only.channelCount(), 3u);
  for (int i = 0; i < 200; ++i) {
    const std::string c = only.next().channel;
    EXPECT_TRUE(c == ch::kEstop || c == ch::kExecRequest || c == ch::kExecStatus) << c;
  }
  EXPECT_THROW(BusFuzzer(1, "NO_SUCH_CHANNEL"), InputError);
  EXPECT_THROW(BusFuzzer(1, "GRTC_(["), InputError);
}

}  // namespace
}  // namespace grtc::fuzz
