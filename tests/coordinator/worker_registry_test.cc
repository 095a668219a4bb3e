// The worker registry on a FakeClock: liveness from heartbeats, free
// workers and the push/reach alternation, other sessions' work cancelled.
#include "grtc/coordinator/worker_registry.h"

#include <gtest/gtest.h>

#include "coordinator/test_messages.h"

namespace grtc::coordinator {
namespace {

using test::heartbeat;
using Strings = std::vector<std::string>;

class WorkerRegistryTest : public ::testing::Test {
 protected:
  FakeClock clock;
  WorkerRegistry registry{"s-1", /*worker_timeout_s=*/1.0, /*verbose=*/false};
};

TEST_F(WorkerRegistryTest, AWorkerSilentForTheTimeoutIsGone) {
  (void)registry.onHeartbeat(heartbeat("worker-a"), clock.now());
  EXPECT_EQ(registry.alive(clock.now()), 1);
  clock.advanceSeconds(0.999);
  EXPECT_TRUE(registry.isAlive("worker-a", clock.now()));
  EXPECT_EQ(registry.freeWorkers(clock.now()), Strings{"worker-a"});
  clock.advanceSeconds(0.001);
  EXPECT_FALSE(registry.isAlive("worker-a", clock.now()));
  EXPECT_EQ(registry.alive(clock.now()), 0);
  EXPECT_TRUE(registry.freeWorkers(clock.now()).empty());
  // A heartbeat brings it back.
  (void)registry.onHeartbeat(heartbeat("worker-a"), clock.now());
  EXPECT_TRUE(registry.isAlive("worker-a", clock.now()));
  EXPECT_FALSE(registry.isAlive("worker-nobody", clock.now()));
}

TEST_F(WorkerRegistryTest, FreeMeansIdleAndUnclaimedPreviousSubproblemsWorkersLast) {
  for (const char* id : {"worker-a", "worker-b", "worker-c"}) (void)registry.onHeartbeat(heartbeat(id), clock.now());
  (void)registry.onHeartbeat(heartbeat("worker-d", true, "s-1/a0/reach/1", "s-1"), clock.now());
  EXPECT_EQ(registry.freeWorkers(clock.now()), (Strings{"worker-a", "worker-b", "worker-c"}));
  registry.setPreviousSubproblemWorkers({"worker-a"});
  EXPECT_EQ(registry.freeWorkers(clock.now()), (Strings{"worker-b", "worker-c", "worker-a"}));
  EXPECT_EQ(registry.claimFree(1, clock.now()), Strings{"worker-b"});
  EXPECT_EQ(registry.freeWorkers(clock.now()), (Strings{"worker-c", "worker-a"}));
  registry.release("worker-b");
  EXPECT_EQ(registry.freeWorkers(clock.now()), (Strings{"worker-b", "worker-c", "worker-a"}));
  const std::vector<ActiveRequest> active = registry.activeRequests(clock.now(), 8);
  ASSERT_EQ(active.size(), 1u);
  EXPECT_EQ(active[0].worker_id, "worker-d");
  EXPECT_EQ(active[0].request_id, "s-1/a0/reach/1");
}

TEST_F(WorkerRegistryTest, OtherSessionsWorkIsCancelledOnceAfterTheStart) {
  const auto leftover = heartbeat("worker-a", true, "old/a0/reach/3", "old");
  EXPECT_FALSE(registry.onHeartbeat(leftover, clock.now()).has_value()) << "before the session starts nothing is cancelled";
  registry.sessionStarted();
  const std::optional<grtc_msgs::plan_cancel_t> c = registry.onHeartbeat(leftover, clock.now());
  ASSERT_TRUE(c.has_value());
  EXPECT_EQ(c->request_id, "old/a0/reach/3");
  EXPECT_EQ(c->worker_id, "worker-a");
  EXPECT_EQ(c->session_id, "s-1");
  EXPECT_EQ(c->reason, "superseded by session s-1");
  EXPECT_FALSE(registry.onHeartbeat(leftover, clock.now()).has_value()) << "cancelled once";
  EXPECT_FALSE(registry.onHeartbeat(heartbeat("worker-b", true, "s-1/a0/reach/1", "s-1"), clock.now()).has_value())
      << "our own session's work";
}

}  // namespace
}  // namespace grtc::coordinator
