// The worker's timers on a fake clock, without sleeps: heartbeats at the
// configured rate and only as the clock moves, the scene wait ending in
// "unknown_scene" exactly when scene_wait_s has passed, and step() telling
// the loop when the next heartbeat is due.
#include <gtest/gtest.h>

#include <chrono>
#include <fstream>
#include <sstream>
#include <vector>

#include "grtc/common/clock.h"
#include "grtc/messaging/bus.h"
#include "grtc/messaging/channels.h"
#include "grtc/messaging/convert.h"
#include "grtc/messaging/memory_bus.h"
#include "grtc/worker/worker.h"

namespace grtc {
namespace {

using grtc_msgs::plan_result_t;
using grtc_msgs::worker_heartbeat_t;
namespace channel = msg::channel;

class WorkerClockTest : public ::testing::Test {
 protected:
  void SetUp() override {
    config_.heartbeat_hz = 4;
    config_.scene_wait_s = 2.0;
    worker_ = std::make_unique<worker::Worker>(worker_bus_, "worker-a", config_);
    subs_.push_back(test_bus_.subscribe<worker_heartbeat_t>(channel::kWorkerHeartbeat,
                                                           [this](const auto& m) { heartbeats_.push_back(m); }));
    subs_.push_back(
        test_bus_.subscribe<plan_result_t>(channel::kPlanResult, [this](const auto& m) { results_.push_back(m); }));
  }
  void TearDown() override { worker_->shutdown(); }

  /// Advances the fake clock by `dt_s` in steps of `step_s`, delivering and stepping each time.
  void run(double dt_s, double step_s = 0.01) {
    for (double t = 0; t < dt_s - 1e-9; t += step_s) {
      clock_.advanceSeconds(step_s);
      raw_->handleAll();
      worker_->step();
      raw_->handleAll();
    }
  }

  FakeClock clock_;
  std::shared_ptr<msg::MemoryBus> raw_ = std::make_shared<msg::MemoryBus>();
  msg::Bus worker_bus_{raw_, "worker-a", clock_};
  msg::Bus test_bus_{raw_, "test-coordinator", clock_};
  worker::WorkerConfig config_;
  std::unique_ptr<worker::Worker> worker_;
  std::vector<msg::Subscription> subs_;
  std::vector<worker_heartbeat_t> heartbeats_;
  std::vector<plan_result_t> results_;
};

TEST_F(WorkerClockTest, HeartbeatsAtTheConfiguredRateOfTheClock) {
  worker_->step();
  raw_->handleAll();
  ASSERT_EQ(heartbeats_.size(), 1u);  // the first at once
  // No time passes: no more heartbeats however often it is stepped.
  for (int i = 0; i < 100; ++i) {
    worker_->step();
    raw_->handleAll();
  }
  EXPECT_EQ(heartbeats_.size(), 1u);
  // 4 Hz over 10 s of the clock: 40 more.
  run(10.0);
  EXPECT_NEAR(static_cast<double>(heartbeats_.size()), 41.0, 1.0);
  for (size_t i = 1; i < heartbeats_.size(); ++i)
    EXPECT_NEAR((heartbeats_[i].header.utime - heartbeats_[i - 1].header.utime) * 1e-6, 0.25, 0.011) << i;
}

TEST_F(WorkerClockTest, StepSaysWhenTheNextHeartbeatIsDue) {
  worker_->step();
  clock_.advanceSeconds(0.1);
  const Clock::duration wait = worker_->step();
  EXPECT_NEAR(std::chrono::duration<double>(wait).count(), 0.15, 1e-6);
}

TEST_F(WorkerClockTest, RequestForAnUnknownSceneAnsweredWhenTheSceneWaitEnds) {
  planner::Subproblem sub;
  sub.kind = planner::SubproblemKind::kReach;
  sub.start = sim::Snapshot(10, 0.0);
  sub.config.time_limit_s = 5;
  grtc_msgs::plan_request_t req = msg::requestFor(sub, "session-1", "session-1/a0/reach/1", "worker-a", "nowhere", 0);
  ASSERT_TRUE(test_bus_.publish(channel::kPlanRequest, req));
  run(1.9);
  EXPECT_TRUE(results_.empty()) << "answered before the scene wait ended";
  EXPECT_TRUE(worker_->busy());
  run(0.2);
  ASSERT_EQ(results_.size(), 1u);
  EXPECT_EQ(results_[0].failure_reason, "unknown_scene");
  EXPECT_FALSE(worker_->busy());
}

TEST_F(WorkerClockTest, RequestStopShutsTheWorkerDown) {
  EXPECT_FALSE(worker_->finished());
  worker_->requestStop();
  EXPECT_TRUE(worker_->finished());
}

}  // namespace
}  // namespace grtc
