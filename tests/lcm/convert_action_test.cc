// action_t to and from the planning core's HighLevelAction (messaging/wire
// convert.h): the push's target radius travels both ways, through a real
// encoding on the typed bus.
#include <gtest/gtest.h>

#include "grtc/common/clock.h"
#include "grtc/messaging/bus.h"
#include "grtc/messaging/channels.h"
#include "grtc/messaging/convert.h"
#include "grtc/messaging/memory_bus.h"

namespace grtc::msg {
namespace {

TEST(ConvertAction, APushsRadiusTravelsBothWays) {
  const planner::HighLevelAction own = planner::HighLevelAction::push("obj_2", 1.487, -0.148, 0.15);
  grtc_msgs::action_t m = actionMessageOf(own, 0.1);
  EXPECT_EQ(m.kind, grtc_msgs::action_t::KIND_PUSH);
  EXPECT_EQ(m.object, "obj_2");
  EXPECT_DOUBLE_EQ(m.target_x, 1.487);
  EXPECT_DOUBLE_EQ(m.target_radius, 0.15) << "the action's own radius wins";
  EXPECT_DOUBLE_EQ(actionMessageOf(planner::HighLevelAction::push("obj_2", 1.4, 0.0), 0.1).target_radius, 0.1)
      << "no radius of its own: the default given";
  EXPECT_DOUBLE_EQ(actionMessageOf(planner::HighLevelAction::reach(), 0.1).target_radius, 0.0);

  // Through the bus: encoded, decoded, validated, then converted back.
  FakeClock clock;
  auto raw = std::make_shared<MemoryBus>();
  Bus sender(raw, "console-test", clock), receiver(raw, "coordinator-test", clock);
  std::vector<planner::HighLevelAction> got;
  Subscription sub = receiver.subscribe<grtc_msgs::action_t>(
      channel::kAction, [&](const grtc_msgs::action_t& a) { got.push_back(actionOf(a)); });
  m.session_id = "s1";
  m.action_id = 1;
  ASSERT_TRUE(sender.publish(channel::kAction, m));
  m.action_id = 2;
  m.target_radius = 0.5;  // out of bounds: dropped as invalid, never converted
  ASSERT_TRUE(sender.publish(channel::kAction, m));
  raw->handleAll();
  ASSERT_EQ(got.size(), 1u);
  EXPECT_EQ(got[0].object, "obj_2");
  ASSERT_TRUE(got[0].target_radius_m.has_value());
  EXPECT_DOUBLE_EQ(*got[0].target_radius_m, 0.15);
  EXPECT_EQ(receiver.counts().at(channel::kAction).invalid, 1);
  EXPECT_TRUE(actionOf(actionMessageOf(planner::HighLevelAction::reach(), 0.1)).isReach());
}

}  // namespace
}  // namespace grtc::msg
