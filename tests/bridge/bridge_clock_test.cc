// The bridge's timeouts on a fake clock (no sleeps): the state server in
// bridge mode, the bridge with its sim backend and the test as the
// coordinator on one MemoryBus, every bus and node reading one FakeClock that
// only the test moves.
#include <gtest/gtest.h>

#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "grtc/bridge/bridge.h"
#include "test_plans.h"
#include "grtc/bridge/robot_sim_driver.h"
#include "grtc/common/clock.h"
#include "grtc/messaging/bus.h"
#include "grtc/messaging/channels.h"
#include "grtc/messaging/convert.h"
#include "grtc/messaging/memory_bus.h"
#include "grtc/sim_server/sim_server.h"
#include "grtc/sim/scene.h"
#include "grtc/sim/world.h"
#include "grtc_msgs/robot_twist_t.hpp"

namespace grtc {
namespace {

namespace ch = msg::channel;
using bridge::Bridge;
using bridge::BridgeConfig;
using grtc_msgs::exec_request_t;
using grtc_msgs::exec_status_t;
using grtc_msgs::world_state_t;

const std::string kEasy = std::string(GRTC_SOURCE_DIR) + "/scenes/easy.xml";

using test::forward;

class BridgeClockTest : public ::testing::Test {
 protected:
  void SetUp() override {
    raw_ = std::make_shared<msg::MemoryBus>();
    raw_->setDropFilter([this](const std::string& channel) {
      if (channel != ch::kObservedState) return false;
      ++observations_sent_;
      return observations_sent_ <= drop_observations_;
    });
    sim_bus_ = std::make_unique<msg::Bus>(raw_, "sim-test", clock_);
    bridge_bus_ = std::make_unique<msg::Bus>(raw_, "bridge-test", clock_);
    coordinator_ = std::make_unique<msg::Bus>(raw_, "coordinator-test", clock_);
    subs_.push_back(coordinator_->subscribe<world_state_t>(ch::kWorldState, [this](const world_state_t& m) { world_ = m; }));
    subs_.push_back(
        coordinator_->subscribe<exec_status_t>(ch::kExecStatus, [this](const exec_status_t& m) { statuses_.push_back(m); }));
    sim_server::SimServerConfig sc;
    sc.executor = "bridge";
    server_ = std::make_unique<sim_server::SimServer>(*sim_bus_, sim_server::serveSceneFile(kEasy), sc);
  }

  void makeBridge(const std::function<void(BridgeConfig&)>& edit = {}) {
    BridgeConfig c;
    c.watchdog_s = 0.5;
    c.pace = 1.0;  // ticks follow the clock
    if (edit) edit(c);
    bridge_ = std::make_unique<Bridge>(*bridge_bus_, bridge::makeSimBackend({}), c);
  }

  /// One turn of every loop at the clock's now: deliver, step the nodes.
  void turn() {
    raw_->handleAll();
    server_->step();
    if (bridge_) bridge_->step();
    if (robot_) robot_->step();
    raw_->handleAll();
  }
  /// `s` seconds in turns of `dt_s`, with the coordinator's heartbeat every
  /// 0.2 s while `heartbeat_`.
  void advance(double s, double dt_s = 0.004) {
    const Clock::time_point end = after(clock_.now(), s);
    while (clock_.now() < end) {
      if (heartbeat_ && secondsSince(clock_, last_heartbeat_) >= 0.2) {
        last_heartbeat_ = clock_.now();
        grtc_msgs::session_status_t st{};
        st.session_id = "session-1";
        st.state = "guidance";
        coordinator_->publish(ch::kSessionStatus, st);
      }
      turn();
      clock_.advanceSeconds(dt_s);
    }
    turn();
  }
  void startBridge(const std::function<void(BridgeConfig&)>& edit = {}) {
    makeBridge(edit);
    advance(0.5);
    ASSERT_TRUE(bridge_->ready());
    ASSERT_EQ(bridge_->currentSession(), "session-1");
  }

  exec_request_t request(const std::string& exec_id, const planner::Plan& plan) {
    exec_request_t r{};
    r.session_id = "session-1";
    r.exec_id = exec_id;
    r.label = exec_id;
    r.start_state_id = world_ ? world_->state_id : 0;
    msg::putPlan(plan, r);
    return r;
  }
  void send(exec_request_t r) { coordinator_->publish(ch::kExecRequest, r); }
  std::optional<exec_status_t> finalOf(const std::string& exec_id) const {
    for (const auto& s : statuses_)
      if (s.exec_id == exec_id && s.state != exec_status_t::STATE_RUNNING) return s;
    return std::nullopt;
  }

  FakeClock clock_;
  std::shared_ptr<msg::MemoryBus> raw_;
  std::unique_ptr<msg::Bus> sim_bus_, bridge_bus_, coordinator_;
  std::vector<msg::Subscription> subs_;
  std::unique_ptr<sim_server::SimServer> server_;
  std::unique_ptr<Bridge> bridge_;
  std::unique_ptr<msg::Bus> robot_bus_;
  std::unique_ptr<bridge::RobotSimDriver> robot_;  ///< behind the lcm backend
  std::optional<world_state_t> world_;
  std::vector<exec_status_t> statuses_;
  bool heartbeat_ = true;
  Clock::time_point last_heartbeat_{};
  int observations_sent_ = 0, drop_observations_ = 0;
};

TEST_F(BridgeClockTest, TheWatchdogStopsTheRobotWhenTheSessionStatusStopsArriving) {
  startBridge();
  exec_request_t r = request("long", forward(0.05, 4.0, 4));
  coordinator_->publish(ch::kExecRequest, r);
  advance(1.0);
  ASSERT_TRUE(bridge_->executing());
  heartbeat_ = false;
  const Clock::time_point silent = last_heartbeat_;
  // Heard 0.5 s ago at most: still running.
  advance(0.5 - secondsSince(clock_, silent) - 0.01);
  EXPECT_FALSE(finalOf("long")) << "stopped before the watchdog's time";
  while (!finalOf("long") && secondsSince(clock_, silent) < 3.0) advance(0.004, 0.004);
  const double stopped_after_s = secondsSince(clock_, silent);
  const std::optional<exec_status_t> s = finalOf("long");
  ASSERT_TRUE(s);
  EXPECT_EQ(s->state, exec_status_t::STATE_FAILED);
  EXPECT_EQ(s->reason, "watchdog");
  EXPECT_LT(s->controls_done, 4);
  // 0.5 s of silence, a tick at most late, then 0.2 s of settling and the adoption.
  EXPECT_GE(stopped_after_s, 0.5 + 0.2);
  EXPECT_LT(stopped_after_s, 0.5 + 0.2 + 0.05);
}

TEST_F(BridgeClockTest, ARequestOlderThanItsMaximumAgeIsRefused) {
  startBridge([](BridgeConfig& c) { c.limits.max_request_age_s = 2.0, c.pace = 0; });
  send(request("old", forward(0.05, 0.5, 1)));
  clock_.advanceSeconds(3.0);  // in transit for 3 s
  turn();
  std::optional<exec_status_t> s = finalOf("old");
  ASSERT_TRUE(s);
  EXPECT_EQ(s->state, exec_status_t::STATE_REFUSED);
  EXPECT_EQ(s->reason, "stale_plan");

  send(request("young", forward(0.05, 0.5, 1)));
  clock_.advanceSeconds(1.0);  // within the age
  advance(0.5);
  s = finalOf("young");
  ASSERT_TRUE(s);
  EXPECT_EQ(s->state, exec_status_t::STATE_DONE) << s->reason;
}

TEST_F(BridgeClockTest, TheObservationIsResentUntilTheServerAdoptsIt) {
  drop_observations_ = 2;  // the first two are lost on the way
  makeBridge([](BridgeConfig& c) { c.resend_s = 0.3; });
  turn();  // the server publishes the scene and state 1; the bridge starts and observes
  turn();
  ASSERT_EQ(observations_sent_, 1);
  advance(0.29);
  EXPECT_EQ(observations_sent_, 1) << "re-sent before resend_s";
  advance(0.02);
  EXPECT_EQ(observations_sent_, 2);
  EXPECT_FALSE(bridge_->ready());
  advance(0.3);
  EXPECT_EQ(observations_sent_, 3);
  EXPECT_TRUE(bridge_->ready()) << "the third copy was not adopted";
  ASSERT_TRUE(world_);
  EXPECT_EQ(world_->source, "observed");
  advance(2.0);
  EXPECT_EQ(observations_sent_, 3) << "re-sent after it was adopted";
}

TEST_F(BridgeClockTest, AnExecutionWhoseObservationIsNeverAdoptedFailsAfterTheTimeout) {
  startBridge([](BridgeConfig& c) { c.pace = 0, c.adopt_timeout_s = 5.0; });
  drop_observations_ = 1000000;  // from now on the server hears none
  send(request("lost", forward(0.05, 0.5, 1)));
  advance(4.9, 0.05);
  EXPECT_FALSE(finalOf("lost")) << "gave up before adopt_timeout_s";
  advance(0.2, 0.05);
  const std::optional<exec_status_t> s = finalOf("lost");
  ASSERT_TRUE(s);
  EXPECT_EQ(s->state, exec_status_t::STATE_FAILED);
  EXPECT_EQ(s->reason, "observation_not_adopted");
  EXPECT_EQ(s->controls_done, 1);
  // Meanwhile it was re-sent every resend_s (0.3 s): 1 + 16 copies in 5 s.
  EXPECT_GE(observations_sent_, 1 + 1 + 16);
}

TEST_F(BridgeClockTest, AStopRequestBrakesTheRobotAndEndsTheLoop) {
  // The lcm backend: what it commands is on the bus for the test to see.
  std::vector<grtc_msgs::robot_twist_t> twists;
  subs_.push_back(coordinator_->subscribe<grtc_msgs::robot_twist_t>(
      ch::kRobotTwist, [&](const grtc_msgs::robot_twist_t& t) { twists.push_back(t); }));
  bridge_ = std::make_unique<Bridge>(*bridge_bus_, bridge::makeLcmBackend(*bridge_bus_, {}), BridgeConfig{});
  advance(0.2);  // the backend starts once the scene and state are known (no mocap: never ready)
  ASSERT_TRUE(bridge_->backend().begun());
  EXPECT_TRUE(twists.empty());
  EXPECT_FALSE(bridge_->finished());
  bridge_->requestStop();
  raw_->handleAll();
  EXPECT_TRUE(bridge_->finished());
  ASSERT_EQ(twists.size(), 1u);
  EXPECT_TRUE(twists[0].stop);
  EXPECT_EQ(twists[0].vx, 0.0);
}

TEST_F(BridgeClockTest, TheLcmBackendDrivesTheReferenceDriverThroughAPlan) {
  // grtc-bridge --backend lcm and grtc-robot-sim in one process, on the fake clock.
  const sim_server::ServedScene served = sim_server::serveSceneFile(kEasy);
  robot_bus_ = std::make_unique<msg::Bus>(raw_, "robot-sim-test", clock_);
  bridge::RobotSimConfig rc;
  rc.scene_label = kEasy;
  robot_ = std::make_unique<bridge::RobotSimDriver>(*robot_bus_, rc, served.mjcf, bridge::Perturbation{},
                                                    sim::World(served.scene).snapshot());
  BridgeConfig c;
  c.watchdog_s = 0.5;
  bridge_ = std::make_unique<Bridge>(*bridge_bus_, bridge::makeLcmBackend(*bridge_bus_, {}), c);
  advance(0.5);
  ASSERT_TRUE(bridge_->ready()) << "the start state was not observed from the mocap frames";
  const double x0 = world_->robot_pose[0];
  send(request("drive", forward(0.05, 2.0, 2)));
  advance(1.0);
  EXPECT_TRUE(bridge_->executing()) << "paced by the clock: a robot takes its time";
  advance(2.0);
  const std::optional<exec_status_t> s = finalOf("drive");
  ASSERT_TRUE(s);
  EXPECT_EQ(s->state, exec_status_t::STATE_DONE) << s->reason;
  EXPECT_EQ(world_->state_id, s->result_state_id);
  EXPECT_EQ(world_->source, "observed");
  EXPECT_NEAR(world_->robot_pose[0] - x0, 0.1, 5e-3);  // 2 s at 0.05 m/s, ramped and servoed
  EXPECT_EQ(robot_->stats().watchdog_stops, 0) << "the bridge's commands came too far apart";
  EXPECT_GT(robot_->stats().commands, 100);
  EXPECT_EQ(robot_->commanded().vx, 0.0) << "not braked after the plan";
}

// Duplication and reordering (issue 14 §2) on the robot's side: every exec
// request arrives twice, the first copy held back behind its resend. The
// robot runs the plan once; a resend after the end (the coordinator missed
// it) is answered with the final status; a request from the state before it
// (a late one) is refused: nothing runs from a stale state.
TEST_F(BridgeClockTest, DuplicatedReorderedAndStaleRequestsMoveTheRobotOnce) {
  startBridge();
  int requests = 0;
  raw_->setFaults([&](const std::string& channel) {
    msg::MemoryBus::Fault f;
    if (channel != ch::kExecRequest) return f;
    f.copies = 2;
    if (requests++ == 0) f.delay = 4;
    return f;
  });
  const exec_request_t r = request("e1", forward(0.05, 0.4, 2));
  send(r);  // held back
  send(r);  // the resend: runs
  advance(3.0);
  ASSERT_TRUE(finalOf("e1").has_value()) << "no final status";
  EXPECT_EQ(finalOf("e1")->state, exec_status_t::STATE_DONE) << finalOf("e1")->reason;
  EXPECT_EQ(bridge_->stats().executed, 1);
  raw_->setFaults({});
  const size_t before = statuses_.size();
  send(r);  // much later, a new sequence number
  advance(0.5);
  ASSERT_GT(statuses_.size(), before);
  EXPECT_EQ(statuses_.back().exec_id, "e1");
  EXPECT_EQ(statuses_.back().state, exec_status_t::STATE_DONE);
  exec_request_t stale = request("e2", forward(0.05, 0.4, 2));
  stale.start_state_id = r.start_state_id;  // planned before e1 ran
  send(stale);
  advance(1.0);
  ASSERT_TRUE(finalOf("e2").has_value());
  EXPECT_EQ(finalOf("e2")->state, exec_status_t::STATE_REFUSED);
  EXPECT_EQ(finalOf("e2")->reason, "stale_start");
  EXPECT_EQ(bridge_->stats().executed, 1) << "the robot moved more than once";
}

}  // namespace
}  // namespace grtc
