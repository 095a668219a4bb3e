// The state server's timing on a fake clock (no sleeps): the periodic scene
// and world state, paced execution and its RUNNING statuses. The server and
// the test's coordinator share one MemoryBus and one FakeClock.
#include <gtest/gtest.h>

#include <memory>
#include <string>
#include <vector>

#include "grtc/common/clock.h"
#include "grtc/messaging/bus.h"
#include "grtc/messaging/channels.h"
#include "grtc/messaging/convert.h"
#include "grtc/messaging/memory_bus.h"
#include "grtc/sim_server/sim_server.h"

namespace grtc {
namespace {

using grtc_msgs::exec_request_t;
using grtc_msgs::exec_status_t;
using grtc_msgs::scene_t;
using grtc_msgs::world_state_t;
using sim_server::SimServer;
using sim_server::SimServerConfig;

const std::string kEasy = std::string(GRTC_SOURCE_DIR) + "/scenes/easy.xml";

class SimServerClockTest : public ::testing::Test {
 protected:
  void SetUp() override {
    raw_ = std::make_shared<msg::MemoryBus>();
    server_bus_ = std::make_unique<msg::Bus>(raw_, "sim-test", clock_);
    client_ = std::make_unique<msg::Bus>(raw_, "coordinator-test", clock_);
    subs_.push_back(client_->subscribe<scene_t>(msg::channel::kScene, [this](const scene_t&) { ++scenes_; }));
    subs_.push_back(
        client_->subscribe<world_state_t>(msg::channel::kWorldState, [this](const world_state_t& m) { states_.push_back(m); }));
    subs_.push_back(
        client_->subscribe<exec_status_t>(msg::channel::kExecStatus, [this](const exec_status_t& m) { statuses_.push_back(m); }));
  }
  void startServer(const SimServerConfig& c) {
    server_ = std::make_unique<SimServer>(*server_bus_, sim_server::serveSceneFile(kEasy), c);
  }
  /// One turn at the clock's now: deliver, step, deliver what it published.
  Clock::duration turn() {
    raw_->handleAll();
    const Clock::duration next = server_->step();
    raw_->handleAll();
    return next;
  }
  void advance(double s) {
    clock_.advanceSeconds(s);
    turn();
  }
  void send(const std::string& exec_id, const planner::Plan& plan) {
    exec_request_t r{};
    r.session_id = "session-1";
    r.exec_id = exec_id;
    r.label = exec_id;
    r.start_state_id = server_->stateId();
    msg::putPlan(plan, r);
    client_->publish(msg::channel::kExecRequest, r);
  }
  size_t running() const {
    size_t n = 0;
    for (const auto& s : statuses_) n += s.state == exec_status_t::STATE_RUNNING;
    return n;
  }

  FakeClock clock_;
  std::shared_ptr<msg::MemoryBus> raw_;
  std::unique_ptr<msg::Bus> server_bus_, client_;
  std::vector<msg::Subscription> subs_;
  std::unique_ptr<SimServer> server_;
  int scenes_ = 0;
  std::vector<world_state_t> states_;
  std::vector<exec_status_t> statuses_;
};

TEST_F(SimServerClockTest, RepublishesTheWorldStateAndTheSceneOnTheirPeriods) {
  SimServerConfig c;
  c.state_rate_hz = 2.0;   // every 0.5 s
  c.scene_period_s = 2.0;
  startServer(c);
  const Clock::duration next = turn();
  EXPECT_EQ(scenes_, 1);
  EXPECT_EQ(states_.size(), 1u);
  EXPECT_DOUBLE_EQ(std::chrono::duration<double>(next).count(), 0.5) << "the next duty is the state in 0.5 s";
  advance(0.49);
  EXPECT_EQ(states_.size(), 1u) << "re-published early";
  advance(0.01);
  EXPECT_EQ(states_.size(), 2u);
  for (int i = 0; i < 2; ++i) advance(0.5);  // t = 1.5
  EXPECT_EQ(states_.size(), 4u);
  EXPECT_EQ(scenes_, 1);
  advance(0.5);  // t = 2.0
  EXPECT_EQ(scenes_, 2);
  EXPECT_EQ(states_.size(), 5u);
  for (const auto& w : states_) EXPECT_EQ(w.state_id, 1);
  EXPECT_EQ(states_.back().header.utime, clock_.wallUtime()) << "stamped with the injected clock";
}

TEST_F(SimServerClockTest, WithoutPeriodsNothingIsRepublished) {
  SimServerConfig c;
  c.state_rate_hz = 0;
  c.scene_period_s = 0;
  startServer(c);
  turn();
  advance(30.0);
  EXPECT_EQ(scenes_, 1);
  EXPECT_EQ(states_.size(), 1u);
}

TEST_F(SimServerClockTest, PacedExecutionAppliesEachControlWhenTheClockReachesItsEnd) {
  SimServerConfig c;
  c.state_rate_hz = 0;
  c.pace = 1.0;  // real time: 3 controls of 0.5 s end at 0.5, 1.0, 1.5 s
  startServer(c);
  turn();
  planner::Plan plan;
  plan.controls.assign(3, {0.05, 0.0, 0.0});
  plan.durations_s.assign(3, 0.5);
  send("paced", plan);
  turn();
  ASSERT_TRUE(server_->executing());
  advance(0.49);
  EXPECT_EQ(server_->stateId(), 1) << "a control applied before its time";
  advance(0.01);
  EXPECT_EQ(server_->stateId(), 2);
  advance(0.5);
  EXPECT_EQ(server_->stateId(), 3);
  EXPECT_TRUE(server_->executing());
  advance(0.5);
  EXPECT_FALSE(server_->executing());
  ASSERT_FALSE(statuses_.empty());
  EXPECT_EQ(statuses_.back().state, exec_status_t::STATE_DONE);
  EXPECT_EQ(statuses_.back().result_state_id, 4);
}

TEST_F(SimServerClockTest, ASlowControlStillShowsTheExecutionAliveOnceASecond) {
  SimServerConfig c;
  c.state_rate_hz = 0;
  c.pace = 1.0;
  startServer(c);
  turn();
  planner::Plan plan;
  plan.controls = {{0.02, 0.0, 0.0}};
  plan.durations_s = {3.0};
  send("slow", plan);
  turn();
  ASSERT_EQ(running(), 1u);  // at once
  advance(0.9);
  EXPECT_EQ(running(), 1u);
  advance(0.1);
  EXPECT_EQ(running(), 2u) << "no RUNNING status after a second without progress";
  EXPECT_EQ(statuses_.back().controls_done, 0);
  // A repeat while it runs is answered with the RUNNING status, and runs nothing.
  send("slow", plan);
  turn();
  EXPECT_EQ(running(), 3u);
  EXPECT_EQ(server_->stats().repeated, 1);
  advance(2.0);
  ASSERT_EQ(statuses_.back().state, exec_status_t::STATE_DONE);
  // Repeated after the end: the final status again.
  const size_t before = statuses_.size();
  send("slow", plan);
  turn();
  ASSERT_EQ(statuses_.size(), before + 1);
  EXPECT_EQ(statuses_.back().state, exec_status_t::STATE_DONE);
  EXPECT_EQ(server_->stats().executed, 1);
  EXPECT_EQ(server_->stats().repeated, 2);
}

// Duplication and reordering (issue 14 §2): the first copy of a request is
// held back behind its resend and arrives last, every request is delivered
// twice. The bus drops the copies and the late original (not newer than what
// it took from that sender); the plan runs once; a later resend (the
// coordinator missed the end) is answered with the remembered final status.
TEST_F(SimServerClockTest, DuplicatedAndReorderedExecRequestsExecuteOnce) {
  SimServerConfig c;
  c.state_rate_hz = 0;
  c.scene_period_s = 0;
  startServer(c);
  turn();
  int requests = 0;
  raw_->setFaults([&](const std::string& channel) {
    msg::MemoryBus::Fault f;
    if (channel != msg::channel::kExecRequest) return f;
    f.copies = 2;
    if (requests++ == 0) f.delay = 3;  // the original: behind its resend
    return f;
  });
  planner::Plan plan;
  plan.controls = {{0.05, 0.0, 0.0}, {0.0, 0.05, 0.0}};
  plan.durations_s = {0.2, 0.2};
  send("e1", plan);  // held back
  send("e1", plan);  // the resend: runs
  turn();
  for (int i = 0; i < 5 && server_->executing(); ++i) advance(0.1);
  ASSERT_FALSE(server_->executing());
  raw_->releaseHeld();
  turn();
  EXPECT_EQ(server_->stats().executed, 1);
  EXPECT_EQ(server_->stateId(), 2) << "one execution: one new state";
  EXPECT_GE(server_bus_->counts()[msg::channel::kExecRequest].duplicate, 2) << server_bus_->countsSummary();
  ASSERT_FALSE(statuses_.empty());
  EXPECT_EQ(statuses_.back().state, exec_status_t::STATE_DONE);
  // Sent again later (new sequence number): the final status again, nothing runs.
  raw_->setFaults({});
  exec_request_t again{};
  again.session_id = "session-1";
  again.exec_id = "e1";
  again.label = "e1";
  again.start_state_id = 1;
  msg::putPlan(plan, again);
  client_->publish(msg::channel::kExecRequest, again);
  const size_t before = statuses_.size();
  turn();
  ASSERT_EQ(statuses_.size(), before + 1);
  EXPECT_EQ(statuses_.back().state, exec_status_t::STATE_DONE);
  EXPECT_EQ(statuses_.back().result_state_id, 2);
  EXPECT_EQ(server_->stats().executed, 1);
  EXPECT_EQ(server_->stats().repeated, 1);
  for (const auto& st : statuses_) EXPECT_NE(st.state, exec_status_t::STATE_REFUSED) << st.reason;
}

// A request planned from a state that is no longer current (it comes after a
// newer execution, as a late resend does) is refused: nothing runs from a
// stale state.
TEST_F(SimServerClockTest, ARequestFromAStateNoLongerCurrentNeverExecutes) {
  SimServerConfig c;
  c.state_rate_hz = 0;
  c.scene_period_s = 0;
  startServer(c);
  turn();
  planner::Plan plan;
  plan.controls = {{0.05, 0.0, 0.0}};
  plan.durations_s = {0.2};
  send("new", plan);  // from state 1
  turn();
  for (int i = 0; i < 5 && server_->executing(); ++i) advance(0.1);
  ASSERT_EQ(server_->stateId(), 2);
  exec_request_t old{};
  old.session_id = "session-1";
  old.exec_id = "old";
  old.label = "old";
  old.start_state_id = 1;  // planned before "new" ran
  msg::putPlan(plan, old);
  client_->publish(msg::channel::kExecRequest, old);
  turn();
  advance(0.5);
  EXPECT_EQ(server_->stats().executed, 1);
  EXPECT_EQ(server_->stateId(), 2);
  ASSERT_FALSE(statuses_.empty());
  EXPECT_EQ(statuses_.back().exec_id, "old");
  EXPECT_EQ(statuses_.back().state, exec_status_t::STATE_REFUSED);
  EXPECT_EQ(statuses_.back().reason, "stale_start");
}

}  // namespace
}  // namespace grtc
