// The reference robot driver (robot_sim_driver.h, docs/robot_driver.md) on a
// MemoryBus and a FakeClock: the test is the bridge, sending robot_twist_t
// and reading mocap_t, and moves time itself.
#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <memory>
#include <sstream>
#include <string>
#include <vector>

#include "grtc/bridge/robot_sim_driver.h"
#include "grtc/common/clock.h"
#include "grtc/common/errors.h"
#include "grtc/messaging/bus.h"
#include "grtc/messaging/channels.h"
#include "grtc/messaging/memory_bus.h"
#include "grtc/sim/scene.h"
#include "grtc/sim/world.h"
#include "grtc_msgs/mocap_t.hpp"
#include "grtc_msgs/robot_twist_t.hpp"

namespace grtc::bridge {
namespace {

const std::string kEasy = std::string(GRTC_SOURCE_DIR) + "/scenes/easy.xml";

std::string readFile(const std::string& path) {
  std::ifstream in(path);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

class RobotSimDriverTest : public ::testing::Test {
 protected:
  void SetUp() override {
    raw_ = std::make_shared<msg::MemoryBus>();
    driver_bus_ = std::make_unique<msg::Bus>(raw_, "robot-sim-test", clock_);
    bridge_bus_ = std::make_unique<msg::Bus>(raw_, "bridge-test", clock_);
    subs_.push_back(bridge_bus_->subscribe<grtc_msgs::mocap_t>(msg::channel::kMocap,
                                                              [this](const grtc_msgs::mocap_t& m) { frames_.push_back(m); }));
    const std::string mjcf = readFile(kEasy);
    scene_ = sim::Scene::loadString(mjcf, kEasy);
    RobotSimConfig c;
    c.scene_label = kEasy;
    c.command_timeout_s = 0.2;
    c.mocap_rate_hz = 100;
    driver_ = std::make_unique<RobotSimDriver>(*driver_bus_, c, mjcf, Perturbation{}, sim::World(scene_).snapshot());
  }

  /// A base-frame twist from the test's "bridge", as the lcm backend sends it.
  void twist(double vx, double vy, double wz, bool stop = false, double valid_for_s = 0.2) {
    grtc_msgs::robot_twist_t t{};
    t.vx = vx, t.vy = vy, t.wz = wz;
    t.valid_for_s = valid_for_s;
    t.stop = stop;
    bridge_bus_->publish(msg::channel::kRobotTwist, t);
  }
  /// `s` seconds of the loop, one physics step of the clock at a time.
  void run(double s) {
    const int steps = static_cast<int>(std::lround(s / driver_->timestep()));
    for (int i = 0; i < steps; ++i) {
      raw_->handleAll();
      driver_->step();
      clock_.advanceSeconds(driver_->timestep());
    }
    raw_->handleAll();
  }
  double robotX() const { return driver_->world().world().robotPose().x; }

  FakeClock clock_;
  std::shared_ptr<msg::MemoryBus> raw_;
  std::unique_ptr<msg::Bus> driver_bus_, bridge_bus_;
  std::vector<msg::Subscription> subs_;
  std::shared_ptr<const sim::Scene> scene_;
  std::unique_ptr<RobotSimDriver> driver_;
  std::vector<grtc_msgs::mocap_t> frames_;
};

TEST_F(RobotSimDriverTest, ATwistHeldByFreshCommandsMovesTheRobot) {
  const Pose2 p0 = driver_->world().world().robotPose();
  const Clock::time_point t0 = clock_.now();
  for (int i = 0; i < 25; ++i) {  // about 0.5 s of commands every 20 ms: never expired
    twist(0.1, 0.0, 0.0);
    run(0.02);
  }
  const double driven_s = secondsSince(clock_, t0);
  EXPECT_EQ(driver_->stats().watchdog_stops, 0);
  EXPECT_EQ(driver_->commanded().vx, 0.1);
  EXPECT_NEAR(static_cast<double>(driver_->stats().steps), driven_s / driver_->timestep(), 1.01) << "physics off the clock";
  // At yaw 0 the base's x is the world's: 0.1 m/s forward (the servo lags a little), not sideways.
  const Pose2 p = driver_->world().world().robotPose();
  EXPECT_GT(p.x - p0.x, 0.8 * 0.1 * driven_s);
  EXPECT_LT(p.x - p0.x, 1.01 * 0.1 * driven_s);
  EXPECT_NEAR(p.y, p0.y, 1e-3);
}

TEST_F(RobotSimDriverTest, TheWatchdogStopsTheBaseWhenCommandsStopArriving) {
  twist(0.1, 0.0, 0.0);
  run(0.18);
  EXPECT_EQ(driver_->stats().watchdog_stops, 0) << "stopped before the command expired";
  EXPECT_EQ(driver_->commanded().vx, 0.1);
  run(0.06);  // past 0.2 s since the command
  EXPECT_EQ(driver_->stats().watchdog_stops, 1);
  EXPECT_EQ(driver_->commanded().vx, 0.0);
  run(0.5);  // braked: the base comes to rest
  const double x = robotX();
  run(0.2);
  EXPECT_NEAR(robotX(), x, 1e-4);
  // A shorter valid_for_s than the driver's own timeout is the one that counts.
  twist(0.1, 0.0, 0.0, false, 0.05);
  run(0.1);
  EXPECT_EQ(driver_->stats().watchdog_stops, 2);
}

TEST_F(RobotSimDriverTest, StopBrakesAtOnceAndCommandsBeyondTheLimitsAreScaledDown) {
  twist(1.0, 0.0, 0.0);  // twice the base's 0.5 m/s
  run(0.02);
  EXPECT_EQ(driver_->stats().clamped, 1);
  EXPECT_DOUBLE_EQ(driver_->commanded().vx, 0.5);
  twist(0.1, 0.0, 0.0, /*stop=*/true);
  run(0.01);
  EXPECT_EQ(driver_->stats().stop_commands, 1);
  EXPECT_EQ(driver_->commanded().vx, 0.0);
}

TEST_F(RobotSimDriverTest, PublishesMocapFramesOfTheRobotAndEveryObjectAtItsRate) {
  driver_->step();
  raw_->handleAll();
  ASSERT_EQ(frames_.size(), 1u) << "the first frame goes out at the first step";
  const grtc_msgs::mocap_t& f = frames_.front();
  EXPECT_EQ(f.capture_utime, clock_.wallUtime());
  ASSERT_EQ(f.num_bodies, static_cast<int32_t>(scene_->objects().size() + 1));
  EXPECT_EQ(f.body_ids[0], kMocapRobotBody);
  for (size_t i = 0; i < scene_->objects().size(); ++i) EXPECT_EQ(f.body_ids[i + 1], scene_->objects()[i].name);
  const Pose2 base = driver_->world().world().robotPose();
  EXPECT_NEAR(f.poses[0][0], base.x, 1e-9);
  EXPECT_NEAR(f.poses[0][1], base.y, 1e-9);
  // 100 Hz: the next frame 10 ms later, not before.
  clock_.advanceSeconds(0.009);
  driver_->step();
  raw_->handleAll();
  EXPECT_EQ(frames_.size(), 1u);
  clock_.advanceSeconds(0.001);
  driver_->step();
  raw_->handleAll();
  EXPECT_EQ(frames_.size(), 2u);
  EXPECT_EQ(driver_->stats().mocap_frames, 2);
}

TEST_F(RobotSimDriverTest, FarBehindTheClockThePhysicsSkipsAheadInsteadOfCatchingUp) {
  driver_->step();
  clock_.advanceSeconds(1.0);  // the process was stalled for a second
  driver_->step();
  EXPECT_EQ(driver_->stats().steps, 13) << "at most 0.1 s of steps at once";
  const Clock::duration next = driver_->step();
  EXPECT_EQ(driver_->stats().steps, 13);
  EXPECT_GT(next, Clock::duration::zero());
}

TEST_F(RobotSimDriverTest, AStopRequestBrakesTheBase) {
  const Clock::time_point t0 = clock_.now();
  twist(0.1, 0.0, 0.0);
  run(0.05);
  ASSERT_EQ(driver_->commanded().vx, 0.1);
  EXPECT_FALSE(driver_->finished());
  driver_->requestStop();
  EXPECT_EQ(driver_->commanded().vx, 0.0);
  EXPECT_TRUE(driver_->finished());
  EXPECT_DOUBLE_EQ(driver_->stats().wall_s, secondsSince(clock_, t0));
}

TEST(RobotSimConfig, BadValuesAreRejectedByFlag) {
  RobotSimConfig c;
  c.mocap_rate_hz = 0;
  try {
    validate(c);
    FAIL() << "accepted a mocap rate of 0";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("--mocap-rate"), std::string::npos) << e.what();
  }
  c = {};
  c.mocap_rate_hz = 2000;
  EXPECT_THROW(validate(c), InputError);
  c = {};
  c.command_timeout_s = -1;
  EXPECT_THROW(validate(c), InputError);
}

}  // namespace
}  // namespace grtc::bridge
