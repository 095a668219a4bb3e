// The executors' endpoint of the execution protocol (exec_endpoint.h) with a
// runner of the test's, on a MemoryBus and a FakeClock: repeats answered
// from the execution in flight or the remembered final statuses, refusals,
// the RUNNING status's rate, the held final status, the order of the end.
#include <gtest/gtest.h>

#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "grtc/common/clock.h"
#include "grtc/messaging/bus.h"
#include "grtc/messaging/channels.h"
#include "grtc/messaging/exec_endpoint.h"
#include "grtc/messaging/memory_bus.h"

namespace grtc::msg {
namespace {

using grtc_msgs::exec_request_t;
using grtc_msgs::exec_status_t;

class TestRunner : public ExecEndpoint::Runner {
 public:
  std::optional<ExecRefusal> admit(const exec_request_t& req) override {
    ++admitted;
    if (endpoint->inFlight()) return ExecRefusal{"busy", "one at a time"};
    if (req.start_state_id != state_id) return ExecRefusal{"stale_start", "not the current state"};
    return std::nullopt;
  }
  int64_t currentStateId() const override { return state_id; }
  void begin(const exec_request_t& req) override { begun.push_back(req.exec_id); }

  ExecEndpoint* endpoint = nullptr;
  int64_t state_id = 5;
  int admitted = 0;
  std::vector<std::string> begun;
};

class ExecEndpointTest : public ::testing::Test {
 protected:
  ExecEndpointTest() {
    raw_ = std::make_shared<MemoryBus>();
    executor_ = std::make_unique<Bus>(raw_, "executor", clock_);
    coordinator_ = std::make_unique<Bus>(raw_, "coordinator", clock_);
    ExecEndpoint::Config c;
    c.remembered_execs = 2;
    c.status_period_s = 0.1;
    c.alive_period_s = 1.0;
    endpoint_ = std::make_unique<ExecEndpoint>(*executor_, runner_, c, clock_);
    runner_.endpoint = endpoint_.get();
    endpoint_->listen();
    subs_.push_back(coordinator_->subscribe<exec_status_t>(channel::kExecStatus,
                                                           [this](const exec_status_t& s) { statuses_.push_back(s); }));
  }

  void send(const std::string& exec_id, int64_t start_state_id = 5) {
    exec_request_t r{};
    r.session_id = "s1";
    r.exec_id = exec_id;
    r.label = exec_id;
    r.start_state_id = start_state_id;
    r.num_controls = 3;
    r.controls.assign(3, {0.01, 0.0, 0.0});
    r.durations_s.assign(3, 1.0);
    coordinator_->publish(channel::kExecRequest, r);
    raw_->handleAll();
  }
  /// Statuses that arrived since the last call.
  std::vector<exec_status_t> fresh() {
    raw_->handleAll();
    std::vector<exec_status_t> out(statuses_.begin() + static_cast<long>(seen_), statuses_.end());
    seen_ = statuses_.size();
    return out;
  }

  FakeClock clock_;
  std::shared_ptr<MemoryBus> raw_;
  std::unique_ptr<Bus> executor_, coordinator_;
  TestRunner runner_;
  std::unique_ptr<ExecEndpoint> endpoint_;
  std::vector<Subscription> subs_;
  std::vector<exec_status_t> statuses_;
  size_t seen_ = 0;
};

TEST_F(ExecEndpointTest, AnAdmittedRequestIsInFlightAndRunningAtOnce) {
  send("e1");
  ASSERT_EQ(runner_.begun, std::vector<std::string>{"e1"});
  ASSERT_NE(endpoint_->inFlight(), nullptr);
  EXPECT_EQ(endpoint_->inFlight()->start_state_id, 5);
  EXPECT_EQ(endpoint_->inFlight()->sender, "coordinator");
  const auto s = fresh();
  ASSERT_EQ(s.size(), 1u);
  EXPECT_EQ(s[0].state, exec_status_t::STATE_RUNNING);
  EXPECT_EQ(s[0].controls_done, 0);
  EXPECT_EQ(s[0].controls_total, 3);
  EXPECT_EQ(s[0].result_state_id, 5);
  EXPECT_EQ(endpoint_->stats().accepted, 1);
}

TEST_F(ExecEndpointTest, ARepeatOfTheExecutionInFlightGetsItsRunningStatusAndStartsNothing) {
  send("e1");
  endpoint_->progress(2);
  fresh();
  send("e1");
  const auto s = fresh();
  ASSERT_EQ(s.size(), 1u);
  EXPECT_EQ(s[0].state, exec_status_t::STATE_RUNNING);
  EXPECT_EQ(s[0].controls_done, 2);
  EXPECT_EQ(runner_.begun.size(), 1u);
  EXPECT_EQ(runner_.admitted, 1) << "a repeat must not reach the runner";
  EXPECT_EQ(endpoint_->stats().repeated, 1);
}

TEST_F(ExecEndpointTest, ARepeatOfAFinishedExecutionGetsItsFinalStatusAgain) {
  send("e1");
  exec_status_t done = endpoint_->outcome(exec_status_t::STATE_DONE, "");
  done.result_state_id = 6;
  endpoint_->finish(done);
  runner_.state_id = 6;
  EXPECT_EQ(endpoint_->inFlight(), nullptr);
  fresh();
  send("e1", 5);  // a retry after a lost status: planned from the old state
  const auto s = fresh();
  ASSERT_EQ(s.size(), 1u);
  EXPECT_EQ(s[0].state, exec_status_t::STATE_DONE);
  EXPECT_EQ(s[0].result_state_id, 6);
  EXPECT_EQ(runner_.begun.size(), 1u);
  EXPECT_EQ(endpoint_->stats().repeated, 1);
  EXPECT_EQ(endpoint_->stats().refused, 0);
}

TEST_F(ExecEndpointTest, OnlyTheLastFinalStatusesAreRemembered) {
  for (const char* id : {"a", "b", "c"}) {
    send(id);
    endpoint_->finish(endpoint_->outcome(exec_status_t::STATE_DONE, ""));
  }
  ASSERT_EQ(endpoint_->remembered().size(), 2u);  // capacity 2: "a" forgotten
  EXPECT_EQ(endpoint_->remembered().front().exec_id, "b");
  send("a");
  EXPECT_EQ(runner_.begun.size(), 4u) << "a forgotten execution is admitted again";
}

TEST_F(ExecEndpointTest, ARefusalCarriesTheCurrentStateAndIsCounted) {
  send("old", 4);
  const auto s = fresh();
  ASSERT_EQ(s.size(), 1u);
  EXPECT_EQ(s[0].state, exec_status_t::STATE_REFUSED);
  EXPECT_EQ(s[0].reason, "stale_start");
  EXPECT_EQ(s[0].result_state_id, 5);
  EXPECT_EQ(s[0].controls_total, 3);
  EXPECT_EQ(endpoint_->inFlight(), nullptr);
  EXPECT_TRUE(runner_.begun.empty());
  EXPECT_EQ(endpoint_->stats().refused, 1);
  EXPECT_EQ(endpoint_->lastRefusal(), "old: stale_start");
  send("other");
  send("busy");
  EXPECT_EQ(fresh().back().reason, "busy");
}

TEST_F(ExecEndpointTest, RunningStatusGoesOutWithProgressAtMostEveryPeriodAndOtherwiseOnceASecond) {
  send("e1");
  fresh();
  endpoint_->progress(1);
  clock_.advanceSeconds(0.05);
  endpoint_->reportProgress();
  EXPECT_TRUE(fresh().empty()) << "progress published before status_period_s";
  clock_.advanceSeconds(0.05);
  endpoint_->reportProgress();
  auto s = fresh();
  ASSERT_EQ(s.size(), 1u);
  EXPECT_EQ(s[0].controls_done, 1);
  // No progress: nothing until a second has passed since the last status.
  clock_.advanceSeconds(0.9);
  endpoint_->reportProgress();
  EXPECT_TRUE(fresh().empty());
  clock_.advanceSeconds(0.1);
  endpoint_->reportProgress();
  s = fresh();
  ASSERT_EQ(s.size(), 1u);
  EXPECT_EQ(s[0].state, exec_status_t::STATE_RUNNING);
  EXPECT_EQ(s[0].controls_done, 1);
}

TEST_F(ExecEndpointTest, AHeldFinalStatusSilencesRepeatsUntilItIsFinished) {
  send("e1");
  exec_status_t done = endpoint_->outcome(exec_status_t::STATE_DONE, "");
  endpoint_->hold(done);
  fresh();
  send("e1");
  clock_.advanceSeconds(5);
  endpoint_->reportProgress();
  EXPECT_TRUE(fresh().empty()) << "neither a RUNNING status nor the final one before finish()";
  done.result_state_id = 6;
  endpoint_->finish(done);
  const auto s = fresh();
  ASSERT_EQ(s.size(), 1u);
  EXPECT_EQ(s[0].state, exec_status_t::STATE_DONE);
  EXPECT_EQ(s[0].result_state_id, 6);
}

TEST_F(ExecEndpointTest, FinishRemembersBeforeTheHookAndPublishesAfterIt) {
  send("e1");
  fresh();
  bool remembered_in_hook = false, in_flight_in_hook = true;
  std::vector<std::string> order;
  const Subscription s = raw_->subscribe("TEST_STATE|" + std::string(channel::kExecStatus),
                                         [&](const RawMessage& m) { order.emplace_back(m.channel); });
  endpoint_->finish(endpoint_->outcome(exec_status_t::STATE_DONE, ""), [&] {
    remembered_in_hook = !endpoint_->remembered().empty();
    in_flight_in_hook = endpoint_->inFlight() != nullptr;
    executor_->publishRaw("TEST_STATE", "x", 1);  // the state server's world state
  });
  raw_->handleAll();
  EXPECT_TRUE(remembered_in_hook);
  EXPECT_FALSE(in_flight_in_hook);
  EXPECT_EQ(order, (std::vector<std::string>{"TEST_STATE", channel::kExecStatus}));
}

TEST(ExecName, KeepsExecIdsThatNameTheirSession) {
  EXPECT_EQ(execName("s1", "s1/e3"), "s1/e3");
  EXPECT_EQ(execName("s1", "e3"), "s1/e3");
  EXPECT_EQ(execStateName(exec_status_t::STATE_FAILED), "failed");
}

}  // namespace
}  // namespace grtc::msg
