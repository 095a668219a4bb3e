// The robot bridge in-process (docs/bridge.md): the state server in bridge
// mode, the bridge with its sim backend and the test as the coordinator, all
// on one in-memory bus (MemoryBus), their loops driven from the test.
#include <gtest/gtest.h>

#include <chrono>
#include <cmath>
#include <fstream>
#include <functional>
#include <sstream>

#include "grtc/bridge/bridge.h"
#include "test_plans.h"
#include "grtc/bridge/real_world.h"
#include "grtc/bridge/safety.h"
#include "grtc/common/errors.h"
#include "grtc/messaging/bus.h"
#include "grtc/messaging/memory_bus.h"
#include "grtc/messaging/lcm_bus.h"
#include "grtc/messaging/channels.h"
#include "grtc/messaging/convert.h"
#include "grtc/sim_server/sim_server.h"
#include "grtc_msgs/bridge_status_t.hpp"
#include "grtc_msgs/estop_t.hpp"

namespace grtc {
namespace {

namespace ch = msg::channel;
using bridge::Bridge;
using bridge::BridgeConfig;
using grtc_msgs::exec_request_t;
using grtc_msgs::exec_status_t;
using grtc_msgs::world_state_t;
using Clock = std::chrono::steady_clock;

const std::string kEasy = std::string(GRTC_SOURCE_DIR) + "/scenes/easy.xml";
const std::string kScene05 = std::string(GRTC_SOURCE_DIR) + "/scenes/bench/scene_05.xml";

std::string readFile(const std::string& path) {
  std::ifstream in(path);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

using test::forward;

double seconds(Clock::duration d) { return std::chrono::duration<double>(d).count(); }

class BridgeTest : public ::testing::Test {
 protected:
  void SetUp() override {
    lcm_ = std::make_shared<msg::MemoryBus>();
    sim_bus_ = std::make_unique<msg::Bus>(lcm_, "sim-test");
    bridge_bus_ = std::make_unique<msg::Bus>(lcm_, "bridge-test");
    coordinator_ = std::make_unique<msg::Bus>(lcm_, "coordinator-test");
    intruder_ = std::make_unique<msg::Bus>(lcm_, "coordinator-other");
    subs_.push_back(coordinator_->subscribe<world_state_t>(ch::kWorldState, [this](const world_state_t& m) { world_ = m; }));
    subs_.push_back(
        coordinator_->subscribe<exec_status_t>(ch::kExecStatus, [this](const exec_status_t& m) { statuses_.push_back(m); }));
    sim_server::SimServerConfig sc;
    sc.executor = "bridge";
    server_ = std::make_unique<sim_server::SimServer>(*sim_bus_, sim_server::serveSceneFile(kEasy), sc);
  }

  void startBridge(bridge::Perturbation p = {}, const std::function<void(BridgeConfig&)>& edit = {}) {
    BridgeConfig c;
    c.watchdog_s = 0.5;
    if (edit) edit(c);
    bridge_ = std::make_unique<Bridge>(*bridge_bus_, bridge::makeSimBackend(p), c);
    ASSERT_TRUE(pollUntil([&] { return bridge_->ready() && world_ && world_->source == "observed"; }))
        << "the start state was not observed and adopted";
  }

  /// The session's heartbeat, as a coordinator sends it at 2 Hz.
  void sessionStatus(msg::Bus& from, const std::string& session_id) {
    grtc_msgs::session_status_t s{};  // value-initialized: every count 0
    s.session_id = session_id;
    s.state = "guidance";
    s.num_active = 0;
    from.publish(ch::kSessionStatus, s);
  }

  /// Drives every loop until `done`; the session status goes out every 0.2 s
  /// unless `heartbeat` is off.
  bool pollUntil(const std::function<bool()>& done, double timeout_s = 10.0) {
    const auto end = Clock::now() + std::chrono::duration<double>(timeout_s);
    while (!done()) {
      if (Clock::now() > end) return false;
      if (heartbeat_ && Clock::now() - last_heartbeat_ > std::chrono::milliseconds(200)) {
        last_heartbeat_ = Clock::now();
        sessionStatus(*coordinator_, "session-1");
      }
      server_->poll(0);
      if (bridge_) bridge_->poll(2);
    }
    return true;
  }
  void pollFor(double s) { pollUntil([] { return false; }, s); }

  exec_request_t request(const std::string& exec_id, const planner::Plan& plan, const std::string& session = "session-1") {
    exec_request_t r{};
    r.session_id = session;
    r.exec_id = exec_id;
    r.label = exec_id;
    r.start_state_id = world_ ? world_->state_id : 0;
    msg::putPlan(plan, r);
    return r;
  }

  /// Sends `r` (from the test's coordinator) and waits for its final status.
  std::optional<exec_status_t> execute(exec_request_t r, msg::Bus* from = nullptr, double timeout_s = 15.0) {
    (from ? *from : *coordinator_).publish(ch::kExecRequest, r);
    std::optional<exec_status_t> out;
    pollUntil(
        [&] {
          for (const auto& s : statuses_)
            if (s.exec_id == r.exec_id && s.state != exec_status_t::STATE_RUNNING) return out = s, true;
          return false;
        },
        timeout_s);
    return out;
  }

  double robotX() const { return world_->robot_pose[0]; }

  std::shared_ptr<msg::MemoryBus> lcm_;
  std::vector<msg::Subscription> subs_;
  std::unique_ptr<msg::Bus> sim_bus_, bridge_bus_, coordinator_, intruder_;
  std::unique_ptr<sim_server::SimServer> server_;
  std::unique_ptr<Bridge> bridge_;
  std::optional<world_state_t> world_;
  std::vector<exec_status_t> statuses_;
  bool heartbeat_ = true;
  Clock::time_point last_heartbeat_{};
};

TEST_F(BridgeTest, ExecutesAPlanAndTheServerAdoptsWhatItObserved) {
  startBridge();
  ASSERT_TRUE(pollUntil([&] { return bridge_->currentSession() == "session-1"; }));
  const int64_t start = world_->state_id;
  const double x0 = robotX();
  const auto done = execute(request("e1", forward(0.05, 2.0, 2)));
  ASSERT_TRUE(done);
  EXPECT_EQ(done->state, exec_status_t::STATE_DONE) << done->reason;
  EXPECT_EQ(done->controls_done, 2);
  EXPECT_EQ(done->result_state_id, start + 1);
  ASSERT_TRUE(pollUntil([&] { return world_->state_id == start + 1; }));
  EXPECT_EQ(world_->source, "observed");
  // 0.1 m forward; the acceleration ramp (2 m/s^2) costs about 0.6 mm.
  EXPECT_NEAR(robotX() - x0, 0.1, 2e-3);
  EXPECT_EQ(bridge_->stats().executed, 1);
  EXPECT_LT(bridge_->stats().max_deviation_m, 0.01);
}

TEST_F(BridgeTest, RefusesPlansOverTheTwistLimitStaleOrFromAnotherSessionAndNothingMoves) {
  startBridge();
  ASSERT_TRUE(pollUntil([&] { return bridge_->currentSession() == "session-1"; }));
  const int64_t state = world_->state_id;
  const double x0 = robotX();
  auto refusal = [&](exec_request_t r, msg::Bus* from = nullptr) {
    const auto s = execute(std::move(r), from, 3.0);
    return s && s->state == exec_status_t::STATE_REFUSED ? s->reason : std::string("not refused");
  };
  EXPECT_EQ(refusal(request("fast", forward(0.3, 1.0))), "twist_limit");
  planner::Plan spin;
  spin.controls = {{0.0, 0.0, 1.0}};
  spin.durations_s = {1.0};
  EXPECT_EQ(refusal(request("spin", spin)), "twist_limit");
  exec_request_t stale = request("stale", forward(0.05, 1.0));
  stale.start_state_id = state - 1;
  EXPECT_EQ(refusal(stale), "stale_start");
  EXPECT_EQ(refusal(request("other", forward(0.05, 1.0), "session-2")), "other_session");
  EXPECT_EQ(refusal(request("intruder", forward(0.05, 1.0)), intruder_.get()), "other_sender");
  // Out of the workspace: 20 m backwards.
  EXPECT_EQ(refusal(request("away", forward(-0.1, 200.0))), "workspace");
  // Invalid in the planner's model: into the shelf's side wall.
  planner::Plan crash;
  crash.controls = {{0.1, 0.0, 0.0}, {0.0, -0.1, 0.0}};
  crash.durations_s = {2.0, 4.0};
  EXPECT_EQ(refusal(request("crash", crash)), "invalid_plan");
  pollFor(0.3);
  EXPECT_EQ(world_->state_id, state) << "a refused plan changed the world";
  EXPECT_EQ(robotX(), x0);
  EXPECT_EQ(bridge_->stats().executed, 0);
  EXPECT_EQ(bridge_->stats().refused, 7);
}

TEST_F(BridgeTest, RefusesARequestSentLongerAgoThanItsMaximumAge) {
  startBridge({}, [](BridgeConfig& c) { c.limits.max_request_age_s = 1e-6; });
  ASSERT_TRUE(pollUntil([&] { return bridge_->currentSession() == "session-1"; }));
  const auto s = execute(request("old", forward(0.05, 1.0)), nullptr, 3.0);
  ASSERT_TRUE(s);
  EXPECT_EQ(s->reason, "stale_plan");
}

TEST_F(BridgeTest, EstopHaltsAtOnceAndLatchesUntilReset) {
  startBridge({}, [](BridgeConfig& c) { c.pace = 1.0; });
  ASSERT_TRUE(pollUntil([&] { return bridge_->currentSession() == "session-1"; }));
  const double x0 = robotX();
  exec_request_t r = request("long", forward(0.05, 4.0, 4));
  coordinator_->publish(ch::kExecRequest, r);
  pollFor(1.0);
  ASSERT_TRUE(bridge_->executing());
  grtc_msgs::estop_t stop{};
  stop.command = grtc_msgs::estop_t::COMMAND_ENGAGE;
  stop.reason = "test";
  coordinator_->publish(ch::kEstop, stop);
  const auto s = execute(r, nullptr, 5.0);  // a repeat: answered with its final status
  ASSERT_TRUE(s);
  EXPECT_EQ(s->state, exec_status_t::STATE_FAILED);
  EXPECT_EQ(s->reason, "estop");
  EXPECT_TRUE(bridge_->estopLatched());
  ASSERT_TRUE(pollUntil([&] { return world_->state_id == s->result_state_id; }));
  // About 1 s of 0.05 m/s: stopped well before the plan's 0.2 m.
  const double moved = robotX() - x0;
  EXPECT_GT(moved, 0.02);
  EXPECT_LT(moved, 0.08);

  const int64_t state = world_->state_id;
  const auto refused = execute(request("after", forward(0.05, 1.0)), nullptr, 3.0);
  ASSERT_TRUE(refused);
  EXPECT_EQ(refused->reason, "estop_latched");
  pollFor(0.3);
  EXPECT_EQ(world_->state_id, state);

  grtc_msgs::estop_t reset{};
  reset.command = grtc_msgs::estop_t::COMMAND_RESET;
  coordinator_->publish(ch::kEstop, reset);
  pollFor(0.1);
  EXPECT_FALSE(bridge_->estopLatched());
  const auto again = execute(request("again", forward(0.05, 0.5)));
  ASSERT_TRUE(again);
  EXPECT_EQ(again->state, exec_status_t::STATE_DONE) << again->reason;
}

// ENGAGE needs no key and is never filtered: 200 of them while latched halt
// every time but add no status of their own (the periodic one, 4 Hz, says
// "latched"); before, each was answered with a status.
TEST_F(BridgeTest, AFloodOfEngagesIsNotAFloodOfStatuses) {
  startBridge({}, [](BridgeConfig& c) { c.pace = 1.0; });
  ASSERT_TRUE(pollUntil([&] { return bridge_->currentSession() == "session-1"; }));
  int statuses = 0;
  bool latched_seen = false;
  const auto sub = coordinator_->subscribe<grtc_msgs::bridge_status_t>(
      ch::kBridgeStatus, [&](const grtc_msgs::bridge_status_t& m) {
        ++statuses;
        latched_seen = m.state == grtc_msgs::bridge_status_t::STATE_ESTOP;
      });
  grtc_msgs::estop_t stop{};
  stop.command = grtc_msgs::estop_t::COMMAND_ENGAGE;
  stop.reason = "flood";
  coordinator_->publish(ch::kEstop, stop);
  ASSERT_TRUE(pollUntil([&] { return latched_seen; }));  // the change is reported at once
  statuses = 0;
  for (int i = 0; i < 200; ++i) coordinator_->publish(ch::kEstop, stop);
  pollFor(0.5);
  EXPECT_TRUE(bridge_->estopLatched());
  EXPECT_GE(statuses, 1);  // the periodic status goes on
  EXPECT_LE(statuses, 4) << "statuses in 0.5 s after 200 ENGAGEs";
}

TEST_F(BridgeTest, WatchdogStopsTheRobotWhenTheCoordinatorFallsSilent) {
  startBridge({}, [](BridgeConfig& c) { c.pace = 1.0, c.watchdog_s = 0.5; });
  ASSERT_TRUE(pollUntil([&] { return bridge_->currentSession() == "session-1"; }));
  exec_request_t r = request("long", forward(0.05, 4.0, 4));
  coordinator_->publish(ch::kExecRequest, r);
  pollFor(0.5);
  ASSERT_TRUE(bridge_->executing());
  heartbeat_ = false;
  const Clock::time_point silent = last_heartbeat_;
  ASSERT_TRUE(pollUntil([&] {
    for (const auto& s : statuses_)
      if (s.exec_id == "long" && s.state != exec_status_t::STATE_RUNNING) return true;
    return false;
  }));
  const Clock::time_point stopped = Clock::now();
  const exec_status_t& s = statuses_.back();
  EXPECT_EQ(s.reason, "watchdog");
  EXPECT_LT(s.controls_done, 4);
  // watchdog 0.5 s after the last heartbeat, then 0.2 s of settling.
  EXPECT_LT(seconds(stopped - silent), 0.5 + 0.2 + 0.3);
}

TEST_F(BridgeTest, ClosedLoopStopsWhenTheWorldDeviatesFromThePlan) {
  bridge::Perturbation p;
  p.tracking_scale_error = 0.3;  // the base runs up to 30 % slow or fast
  p.seed = 3;
  startBridge(p, [](BridgeConfig& c) { c.deviation_limit_m = 0.01; });
  ASSERT_TRUE(pollUntil([&] { return bridge_->currentSession() == "session-1"; }));
  const auto s = execute(request("off", forward(0.1, 2.0, 2)));
  ASSERT_TRUE(s);
  EXPECT_EQ(s->state, exec_status_t::STATE_FAILED);
  EXPECT_EQ(s->reason, "deviation");
  EXPECT_GT(bridge_->stats().max_deviation_m, 0.01);
  // The server holds what the robot saw: the coordinator plans from it.
  ASSERT_TRUE(pollUntil([&] { return world_->state_id == s->result_state_id; }));
  EXPECT_EQ(world_->source, "observed");
}

TEST_F(BridgeTest, OpenLoopRunsTheWholePlanWhateverTheDeviation) {
  bridge::Perturbation p;
  p.tracking_scale_error = 0.3;
  p.seed = 3;
  startBridge(p, [](BridgeConfig& c) { c.deviation_limit_m = 0; });
  ASSERT_TRUE(pollUntil([&] { return bridge_->currentSession() == "session-1"; }));
  const auto s = execute(request("off", forward(0.1, 2.0, 2)));
  ASSERT_TRUE(s);
  EXPECT_EQ(s->state, exec_status_t::STATE_DONE) << s->reason;
  EXPECT_GT(bridge_->stats().max_deviation_m, 0.01);
}

// ---- pieces ----

TEST(Safety, LimiterRampsWithinTheAccelerationAndClampsTheTwist) {
  bridge::SafetyLimits l;
  l.max_linear_mps = 0.1, l.max_linear_accel = 1.0, l.max_angular_rps = 0.2, l.max_angular_accel = 1.0;
  bridge::TwistLimiter lim(l);
  sim::Twist t = lim.next({0.5, 0.0, 0.5}, 0.02);
  EXPECT_NEAR(t.vx, 0.02, 1e-12);  // 1 m/s^2 for 20 ms
  EXPECT_NEAR(t.wz, 0.02, 1e-12);
  for (int i = 0; i < 100; ++i) t = lim.next({0.5, 0.0, 0.5}, 0.02);
  EXPECT_NEAR(t.vx, 0.1, 1e-12);  // clamped to the twist limit
  EXPECT_NEAR(t.wz, 0.2, 1e-12);
  lim.reset();
  EXPECT_EQ(lim.current().vx, 0.0);
}

TEST(Safety, BadLimitsAreRejectedByName) {
  bridge::SafetyLimits l;
  l.max_linear_mps = -1;
  EXPECT_THROW(bridge::validate(l), InputError);
  BridgeConfig c;
  c.deviation_limit_m = -0.1;
  try {
    bridge::validate(c);
    FAIL() << "accepted a negative deviation limit";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("--deviation-limit"), std::string::npos) << e.what();
  }
  c = {};
  c.limits.workspace = {1, 0, 0, 1};
  EXPECT_THROW(bridge::validate(c), InputError);
}

TEST(ObservedState, NoisyObservationsAreProjectedOntoRestingPoses) {
  // MuJoCo 2.2 drops a yawed, almost upright cylinder through the table; an
  // observation's noise makes exactly such poses. Adopted, they must rest.
  const std::string mjcf = readFile(kScene05);
  auto scene = sim::Scene::loadString(mjcf, kScene05);
  sim::World world(scene);
  bridge::Perturbation p = bridge::perturbationPreset("strong");
  bridge::SimulatedRealWorld real(mjcf, kScene05, p);
  real.reset(world.snapshot());
  const bridge::Observation o = real.observe();
  grtc_msgs::observed_state_t m = msg::observedStateOf(world, "scene", msg::nowUtime());
  for (int k = 0; k < 3; ++k) m.robot_pose[k] = o.robot[k];
  for (size_t i = 0; i < o.objects.size(); ++i) {
    const auto& b = o.objects[i];
    m.object_poses[i] = {b.x, b.y, b.z, b.qw, b.qx, b.qy, b.qz};
  }
  msg::applyObserved(m, world);
  ASSERT_EQ(world.checkState(), sim::Violation::kNone);
  for (size_t i = 0; i < scene->objects().size(); ++i) {
    EXPECT_EQ(world.objectTilt(static_cast<int>(i)), 0.0) << scene->objects()[i].name;
    EXPECT_NEAR(world.objectPose(static_cast<int>(i)).x, o.objects[i].x, 1e-12);
  }
  std::vector<Pose2> before;
  for (size_t i = 0; i < scene->objects().size(); ++i) before.push_back(world.objectPose(static_cast<int>(i)));
  const sim::RolloutResult r = world.applyTwist({0, 0, 0}, 3.0);
  EXPECT_TRUE(r.valid()) << sim::violationName(r.violation);
  for (size_t i = 0; i < before.size(); ++i) {
    const Pose2 p2 = world.objectPose(static_cast<int>(i));
    EXPECT_LT(std::hypot(p2.x - before[i].x, p2.y - before[i].y), 2e-3) << scene->objects()[i].name << " moved at rest";
  }
}

TEST(ObservedState, AnObservationNamingOtherObjectsIsRejected) {
  auto scene = sim::Scene::loadFile(kEasy);
  sim::World world(scene);
  grtc_msgs::observed_state_t m = msg::observedStateOf(world, "scene", msg::nowUtime());
  m.object_names[0] = "no_such_object";
  try {
    msg::applyObserved(m, world);
    FAIL() << "accepted an unknown object";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("no_such_object"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace grtc
