// The console's node on a MemoryBus with a fake clock: what the bus says
// reaches the model; what the operator does leaves on the right channels
// (an action, the "*" cancel, the e-stop in kEstopCopies copies); the bridge
// counts as silent after kBridgeSilentS of the bus's clock.
#include <gtest/gtest.h>

#include <fstream>
#include <sstream>
#include <vector>

#include "grtc/common/clock.h"
#include "grtc/console/console_node.h"
#include "grtc/messaging/channels.h"
#include "grtc/messaging/convert.h"
#include "grtc/messaging/memory_bus.h"
#include "grtc/sim/scene.h"
#include "grtc/sim/world.h"
#include "grtc_msgs/estop_t.hpp"
#include "grtc_msgs/plan_cancel_t.hpp"

namespace grtc::console {
namespace {

namespace ch = msg::channel;

std::string readFile(const std::string& path) {
  std::ifstream in(path);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

class ConsoleNodeTest : public ::testing::Test {
 protected:
  void SetUp() override {
    subs_.push_back(coordinator_.subscribe<grtc_msgs::action_t>(ch::kAction, [this](const auto& m) { actions_.push_back(m); }));
    subs_.push_back(
        coordinator_.subscribe<grtc_msgs::plan_cancel_t>(ch::kPlanCancel, [this](const auto& m) { cancels_.push_back(m); }));
    subs_.push_back(coordinator_.subscribe<grtc_msgs::estop_t>(ch::kEstop, [this](const auto& m) { estops_.push_back(m); }));
  }
  void deliver() { raw_->handleAll(); }

  /// The state server's scene and state, and a session waiting for guidance.
  void sessionWaiting() {
    const std::string mjcf = readFile(std::string(GRTC_SOURCE_DIR) + "/scenes/bench/scene_02.xml");
    grtc_msgs::scene_t scene{};
    scene.scene_id = msg::sceneIdOf(mjcf);
    scene.name = "scene_02";
    scene.mjcf = mjcf;
    sim_.publish(ch::kScene, scene);
    sim::World world(sim::Scene::loadString(mjcf, "scene_02"));
    grtc_msgs::world_state_t state = msg::worldStateOf(world, scene.scene_id, 1, "sim");
    sim_.publish(ch::kWorldState, state);
    grtc_msgs::session_status_t status{};
    status.session_id = "s1";
    status.scene_id = scene.scene_id;
    status.state = "guidance";
    status.source = "console";
    coordinator_.publish(ch::kSessionStatus, status);
    deliver();
  }

  FakeClock clock_;
  std::shared_ptr<msg::MemoryBus> raw_ = std::make_shared<msg::MemoryBus>();
  msg::Bus console_bus_{raw_, "console-test", clock_};
  msg::Bus coordinator_{raw_, "coordinator-test", clock_};
  msg::Bus sim_{raw_, "sim-test", clock_};
  ConsoleNode node_{console_bus_};
  std::vector<msg::Subscription> subs_;
  std::vector<grtc_msgs::action_t> actions_;
  std::vector<grtc_msgs::plan_cancel_t> cancels_;
  std::vector<grtc_msgs::estop_t> estops_;
};

TEST_F(ConsoleNodeTest, BusMessagesReachTheModel) {
  EXPECT_EQ(node_.model().scene(), nullptr);
  sessionWaiting();
  ASSERT_NE(node_.model().scene(), nullptr);
  ASSERT_TRUE(node_.model().world().has_value());
  EXPECT_EQ(node_.model().sessionId(), "s1");
  EXPECT_TRUE(node_.model().awaitingGuidance());
}

TEST_F(ConsoleNodeTest, OperatorActionsLeaveOnTheirChannels) {
  sessionWaiting();
  ASSERT_TRUE(node_.model().onCommand("push obj_2 1.487 -0.148")) << node_.model().message();
  ASSERT_TRUE(node_.model().onCommand("cancel")) << node_.model().message();
  ASSERT_TRUE(node_.model().estop(true));
  deliver();
  ASSERT_EQ(actions_.size(), 1u);
  EXPECT_EQ(actions_[0].object, "obj_2");
  EXPECT_EQ(actions_[0].session_id, "s1");
  EXPECT_EQ(actions_[0].header.sender_id, "console-test");
  ASSERT_EQ(cancels_.size(), 1u);
  EXPECT_EQ(cancels_[0].request_id, "*");
  EXPECT_EQ(cancels_[0].session_id, "s1");
  ASSERT_EQ(estops_.size(), static_cast<size_t>(kEstopCopies));
  for (const auto& e : estops_) EXPECT_EQ(e.command, grtc_msgs::estop_t::COMMAND_ENGAGE);
}

TEST_F(ConsoleNodeTest, BridgeSilentOnTheBusClock) {
  grtc_msgs::bridge_status_t b{};
  b.session_id = "s1";
  b.state = grtc_msgs::bridge_status_t::STATE_IDLE;
  b.backend = "sim";
  msg::Bus bridge(raw_, "bridge-test", clock_);
  bridge.publish(ch::kBridgeStatus, b);
  deliver();
  ASSERT_TRUE(node_.model().bridgeStatus().has_value()) << console_bus_.countsSummary();
  EXPECT_FALSE(node_.model().robotAlert(node_.model().now()));
  clock_.advanceSeconds(kBridgeSilentS + 0.1);
  EXPECT_TRUE(node_.model().robotAlert(node_.model().now()));
}

}  // namespace
}  // namespace grtc::console
