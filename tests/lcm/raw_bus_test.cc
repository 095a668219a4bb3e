// The transports under the typed bus: MemoryBus (order, regex channels,
// unsubscribe, loss filter), LcmBus over memq (the same contract; a
// handler's exception leaves handle() instead of vanishing in LCM's C loop),
// LogBus (a session log read back event by event), and the typed bus on top
// (a handler's bug surfaces; a subscription outliving its bus is harmless).
#include <gtest/gtest.h>

#include <filesystem>
#include <stdexcept>
#include <string>
#include <vector>

#include "grtc/common/clock.h"
#include "grtc/messaging/bus.h"
#include "grtc/messaging/lcm_bus.h"
#include "grtc/messaging/log_bus.h"
#include "grtc/messaging/memory_bus.h"
#include "grtc/messaging/session_log.h"
#include "grtc_msgs/estop_t.hpp"

namespace grtc::msg {
namespace {

std::string text(const RawMessage& m) { return {static_cast<const char*>(m.data), m.size}; }

bool send(RawBus& bus, const std::string& channel, const std::string& payload) {
  return bus.publish(channel, payload.data(), payload.size());
}

TEST(MemoryBus, DeliversInPublishOrderToEveryMatchingSubscription) {
  MemoryBus bus;
  std::vector<std::string> all, plans;
  const Subscription a = bus.subscribe("GRTC_.*", [&](const RawMessage& m) { all.push_back(std::string(m.channel) + "=" + text(m)); });
  const Subscription b = bus.subscribe("GRTC_PLAN", [&](const RawMessage& m) { plans.push_back(text(m)); });
  send(bus, "GRTC_PLAN", "1");
  send(bus, "GRTC_PLAN_RESULT", "2");  // "GRTC_PLAN" must match the whole name
  send(bus, "OTHER", "3");
  send(bus, "GRTC_PLAN", "4");
  EXPECT_EQ(bus.queued(), 4u);
  EXPECT_EQ(bus.handleAll(), 4);
  EXPECT_EQ(all, (std::vector<std::string>{"GRTC_PLAN=1", "GRTC_PLAN_RESULT=2", "GRTC_PLAN=4"}));
  EXPECT_EQ(plans, (std::vector<std::string>{"1", "4"}));
  EXPECT_EQ(bus.handle(0), 0);
}

TEST(MemoryBus, UnsubscribedHandlerHearsNothingMore) {
  MemoryBus bus;
  int calls = 0;
  Subscription s = bus.subscribe("X", [&](const RawMessage&) { ++calls; });
  send(bus, "X", "a");
  bus.handleAll();
  s.reset();
  send(bus, "X", "b");
  bus.handleAll();
  EXPECT_EQ(calls, 1);
  // Moving a subscription keeps it; the moved-from handle does nothing.
  Subscription t = bus.subscribe("X", [&](const RawMessage&) { ++calls; });
  Subscription u = std::move(t);
  t.reset();
  send(bus, "X", "c");
  bus.handleAll();
  EXPECT_EQ(calls, 2);
}

TEST(MemoryBus, HandlerPublishingDuringDeliveryIsQueuedAfter) {
  MemoryBus bus;
  std::vector<std::string> seen;
  const Subscription s = bus.subscribe("X", [&](const RawMessage& m) {
    seen.push_back(text(m));
    if (text(m) == "ping") send(bus, "X", "pong");
  });
  send(bus, "X", "ping");
  send(bus, "X", "second");
  bus.handleAll();
  EXPECT_EQ(seen, (std::vector<std::string>{"ping", "second", "pong"}));
}

TEST(MemoryBus, DropFilterLosesDatagrams) {
  MemoryBus bus;
  int calls = 0;
  const Subscription s = bus.subscribe(".*", [&](const RawMessage&) { ++calls; });
  int n = 0;
  bus.setDropFilter([&](const std::string&) { return ++n % 2 == 0; });  // every second one lost
  for (int i = 0; i < 10; ++i) send(bus, "X", "m");
  EXPECT_EQ(bus.handleAll(), 5);
  EXPECT_EQ(calls, 5);
}

// The faults of a real network, deterministically (issue 14 §2).
TEST(MemoryBus, FaultsDuplicateAndReorderDatagrams) {
  MemoryBus bus;
  std::vector<std::string> seen;
  const Subscription s = bus.subscribe(".*", [&](const RawMessage& m) { seen.push_back(text(m)); });
  bus.setFaults([](const std::string& channel) {
    MemoryBus::Fault f;
    if (channel == "DUP") f.copies = 2;
    if (channel == "LATE") f.delay = 2;  // after the next two datagrams
    if (channel == "LOST") f.drop = true;
    return f;
  });
  send(bus, "LATE", "late");
  send(bus, "DUP", "twice");
  send(bus, "LOST", "lost");
  send(bus, "X", "a");
  EXPECT_EQ(bus.held(), 0u);
  send(bus, "LATE", "still held");
  EXPECT_EQ(bus.held(), 1u);
  bus.handleAll();
  EXPECT_EQ(seen, (std::vector<std::string>{"twice", "twice", "a", "late"}));
  bus.releaseHeld();
  EXPECT_EQ(bus.held(), 0u);
  bus.handleAll();
  EXPECT_EQ(seen.back(), "still held");
}

TEST(MemoryBus, HandlerExceptionLeavesHandleAndTheBusGoesOn) {
  MemoryBus bus;
  std::vector<std::string> seen;
  const Subscription s = bus.subscribe("X", [&](const RawMessage& m) {
    seen.push_back(text(m));
    if (text(m) == "bad") throw std::logic_error("a bug");
  });
  send(bus, "X", "bad");
  send(bus, "X", "good");
  EXPECT_THROW(bus.handle(0), std::logic_error);
  EXPECT_EQ(bus.handle(0), 1);
  EXPECT_EQ(seen, (std::vector<std::string>{"bad", "good"}));
}

TEST(LcmBus, MemqKeepsTheSameContract) {
  LcmBus bus("memq://");
  std::vector<std::string> seen;
  Subscription s = bus.subscribe("GRTC_.*", [&](const RawMessage& m) {
    seen.push_back(text(m));
    if (text(m) == "bad") throw std::logic_error("a bug");
  });
  send(bus, "GRTC_A", "one");
  send(bus, "GRTC_A", "bad");
  send(bus, "NOT_OURS", "x");
  send(bus, "GRTC_B", "two");
  EXPECT_EQ(bus.handle(0), 1);
  EXPECT_THROW(bus.handle(0), std::logic_error);
  EXPECT_GE(bus.handle(0), 0);  // NOT_OURS: nothing handled, LCM still counts the dispatch
  while (bus.handle(0) > 0) {
  }
  EXPECT_EQ(seen, (std::vector<std::string>{"one", "bad", "two"}));
  s.reset();
  send(bus, "GRTC_A", "after");
  while (bus.handle(0) > 0) {
  }
  EXPECT_EQ(seen.size(), 3u);
}

TEST(LcmBus, BadUrlIsOneLineNamingIt) {
  try {
    LcmBus bus("udpm://10.1.2.3:7667");
    FAIL() << "a unicast address was accepted";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("10.1.2.3"), std::string::npos) << e.what();
  }
}

TEST(LogBus, SessionLogReadsBackEventByEvent) {
  const std::string path = testing::TempDir() + "/raw_bus_test.lcmlog";
  std::filesystem::remove(path);
  FakeClock clock;
  {
    MemoryBus bus;
    SessionLog log(bus, path, clock);
    send(bus, "GRTC_ONE", "first");
    clock.advanceSeconds(1.5);
    bus.handleAll();
    send(bus, "OTHER", "not logged");
    send(bus, "GRTC_TWO", "second");
    clock.advanceSeconds(1.0);
    bus.handleAll();
    EXPECT_EQ(log.events(), 2);
  }
  LogBus replay(path);
  std::vector<std::string> seen;
  std::vector<int64_t> stamps;
  const Subscription s = replay.subscribe("GRTC_.*", [&](const RawMessage& m) {
    seen.push_back(std::string(m.channel) + "=" + text(m));
    stamps.push_back(m.recv_utime);
  });
  EXPECT_FALSE(replay.publish("GRTC_X", "x", 1));
  while (replay.handle(0) > 0) {
  }
  EXPECT_TRUE(replay.atEnd());
  EXPECT_EQ(replay.events(), 2);
  EXPECT_EQ(seen, (std::vector<std::string>{"GRTC_ONE=first", "GRTC_TWO=second"}));
  ASSERT_EQ(stamps.size(), 2u);
  EXPECT_EQ(stamps[1] - stamps[0], 1000000);  // the fake clock's second between the two deliveries
}

TEST(LogBus, MissingFileIsAnInputErrorNamingIt) {
  EXPECT_THROW(LogBus("/nonexistent/dir/x.lcmlog"), InputError);
}

grtc_msgs::estop_t estop(const char* reason) {
  grtc_msgs::estop_t e{};
  e.command = grtc_msgs::estop_t::COMMAND_ENGAGE;
  e.reason = reason;
  return e;
}

TEST(TypedBus, HeaderStampsComeFromTheInjectedClock) {
  auto raw = std::make_shared<MemoryBus>();
  FakeClock clock;
  Bus a(raw, "a", clock), b(raw, "b", clock);
  std::vector<grtc_msgs::estop_t> got;
  const Subscription s = b.subscribe<grtc_msgs::estop_t>("GRTC_ESTOP", [&](const auto& m) { got.push_back(m); });
  grtc_msgs::estop_t e = estop("one");
  a.publish("GRTC_ESTOP", e);
  clock.advanceSeconds(2);
  e = estop("two");
  a.publish("GRTC_ESTOP", e);
  raw->handleAll();
  ASSERT_EQ(got.size(), 2u);
  EXPECT_EQ(got[0].header.utime, clock.wallUtime() - 2000000);
  EXPECT_EQ(got[1].header.utime, clock.wallUtime());
}

TEST(TypedBus, HandlerBugSurfacesAndIsCountedRejected) {
  auto raw = std::make_shared<MemoryBus>();
  Bus a(raw, "a"), b(raw, "b");
  const Subscription s = b.subscribe<grtc_msgs::estop_t>("GRTC_ESTOP", [&](const auto&) -> void {
    throw std::out_of_range("index 7");
  });
  grtc_msgs::estop_t e = estop("x");
  a.publish("GRTC_ESTOP", e);
  EXPECT_THROW(b.handle(0), std::out_of_range);
  EXPECT_EQ(b.counts()["GRTC_ESTOP"].rejected, 1);
}

TEST(TypedBus, SubscriptionOutlivingItsBusHearsNothing) {
  auto raw = std::make_shared<MemoryBus>();
  Bus sender(raw, "sender");
  int calls = 0;
  Subscription s;
  {
    Bus gone(raw, "gone");
    s = gone.subscribe<grtc_msgs::estop_t>("GRTC_ESTOP", [&](const auto&) { ++calls; });
  }
  grtc_msgs::estop_t e = estop("x");
  sender.publish("GRTC_ESTOP", e);
  EXPECT_EQ(raw->handleAll(), 1);
  EXPECT_EQ(calls, 0);
}

}  // namespace
}  // namespace grtc::msg
