// Strings on the wire: identifiers are printable ASCII, free text has no
// control characters but tab and newline, anything printed from the wire
// goes through printable(), and a sender's free text through sanitizedText().
// A heartbeat whose worker id holds a control byte is dropped as invalid
// (a mutated heartbeat registered phantom workers before).
#include <gtest/gtest.h>

#include <string>

#include "grtc/messaging/bus.h"
#include "grtc/messaging/channels.h"
#include "grtc/messaging/memory_bus.h"
#include "grtc/messaging/validate.h"

namespace grtc::msg {
namespace {

TEST(WireStrings, IdentifiersArePrintableAsciiWithoutSpaces) {
  EXPECT_EQ(idProblem("worker-a_1/a0/reach/3"), "");
  EXPECT_NE(idProblem("worker a"), "");
  EXPECT_NE(idProblem(std::string("w\x02", 2)), "");
  EXPECT_NE(idProblem("w\x1b[2J"), "");
  EXPECT_NE(idProblem("caf\xc3\xa9"), "");  // UTF-8 is text, not an id
  EXPECT_NE(idProblem(std::string(MessageLimits::kMaxId + 1, 'x')), "");
  EXPECT_EQ(idProblem(std::string(MessageLimits::kMaxId, 'x')), "");
}

TEST(WireStrings, TextRefusesControlsButTabAndNewline) {
  EXPECT_EQ(textProblem("push: timeout\tafter 10 s\nsecond line"), "");
  EXPECT_EQ(textProblem("caf\xc3\xa9 \xe2\x9c\x93"), "");  // UTF-8
  EXPECT_NE(textProblem("\x1b[31mred"), "");                 // ESC
  EXPECT_NE(textProblem("line\rover"), "");                  // CR: forges a log line
  EXPECT_NE(textProblem("\xc2\x9b" "31m"), "");              // C1 CSI
  EXPECT_NE(textProblem("\xff\xfe"), "");                    // not UTF-8
  EXPECT_NE(textProblem("\xc0\xaf"), "");                    // overlong
}

TEST(WireStrings, PrintableEscapesWhatATerminalWouldObey) {
  EXPECT_EQ(printable("plain text"), "plain text");
  EXPECT_EQ(printable("caf\xc3\xa9"), "caf\xc3\xa9");
  EXPECT_EQ(printable(std::string("a\x02" "b\x0f", 4)), "a\\x02b\\x0f");
  EXPECT_EQ(printable("\x1b[2J"), "\\x1b[2J");
  EXPECT_EQ(printable("one\ntwo"), "one\\x0atwo");
  EXPECT_EQ(printable("\xc2\x9b"), "\\xc2\\x9b");
  EXPECT_EQ(printable("\xff"), "\\xff");
}

TEST(WireStrings, SanitizedTextPassesTheTextRule) {
  const std::string dirty = std::string("bad\x1b[0m \r\x01 input\n\xff", 18);
  const std::string clean = sanitizedText(dirty);
  EXPECT_EQ(textProblem(clean), "") << printable(clean);
  EXPECT_EQ(clean, "bad [0m    input\n ");
  EXPECT_EQ(sanitizedText("caf\xc3\xa9", 4), "caf");  // never cuts a character in two
}

TEST(WireStrings, HeartbeatWithAControlByteInItsIdIsDropped) {
  auto raw = std::make_shared<MemoryBus>();
  Bus sender(raw, "fuzz"), receiver(raw, "coordinator");
  int heard = 0;
  const Subscription s =
      receiver.subscribe<grtc_msgs::worker_heartbeat_t>(channel::kWorkerHeartbeat, [&](const auto&) { ++heard; });
  grtc_msgs::worker_heartbeat_t hb{};
  hb.worker_id = std::string("worker-\x02", 8);
  hb.host = "host";
  sender.publish(channel::kWorkerHeartbeat, hb);
  hb.worker_id = "worker-a";
  hb.host = "host\x1b]0;owned\x07";
  sender.publish(channel::kWorkerHeartbeat, hb);
  hb.host = "host";
  sender.publish(channel::kWorkerHeartbeat, hb);
  raw->handleAll();
  EXPECT_EQ(heard, 1);
  EXPECT_EQ(receiver.counts()[channel::kWorkerHeartbeat].invalid, 2);
}

}  // namespace
}  // namespace grtc::msg
