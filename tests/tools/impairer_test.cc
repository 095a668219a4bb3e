// The impairing relay's model (tools/impair_relay): configuration errors, and the schedule's
// figures over many datagrams against what each link asks for.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

#include "grtc/common/errors.h"
#include "grtc/impair/impairer.h"

namespace grtc::impair {
namespace {

RelayConfig config(const std::string& text) { return parseRelayConfig(text, "relay.conf"); }

TEST(RelayConfig, ParsesSegmentsAndCuts) {
  const RelayConfig c = config("# a lab\nsegment a b1\nsegment b b2 delay_ms=20 jitter_ms=10 dup=0.05\ncut a b\n");
  ASSERT_EQ(c.segments.size(), 2u);
  EXPECT_EQ(c.segments[1].device, "b2");
  EXPECT_DOUBLE_EQ(c.segments[1].link.delay_ms, 20);
  EXPECT_DOUBLE_EQ(c.segments[1].link.dup, 0.05);
  EXPECT_TRUE(c.cut(1, 0));
}

TEST(RelayConfig, RejectsBadLinesNamingThem) {
  auto message = [](const std::string& text) {
    try {
      config(text);
    } catch (const InputError& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  EXPECT_EQ(message("segment a b1\nsegment b b2 dup=2\n"), "relay.conf:2: dup must be in [0, 1], got 2");
  EXPECT_EQ(message("segment a b1\nsegment b b2 delay=3\n"),
            "relay.conf:2: unknown impairment 'delay' (delay_ms, jitter_ms, dup, reorder, reorder_gap_ms)");
  EXPECT_EQ(message("segment a b1\nsegment b b2 jitter_ms=x\n"), "relay.conf:2: jitter_ms: 'x' is not a number");
  EXPECT_EQ(message("segment a b1\nsegment b b2\ncut a z\n"), "relay.conf: cut names an unknown segment 'z'");
  EXPECT_EQ(message("segment a b1\n"), "relay.conf: at least two segments are needed");
  EXPECT_EQ(message("segment a b1\nsegment a b2\n"), "relay.conf:2: segment 'a' given twice");
  EXPECT_EQ(message("route a b\n"), "relay.conf:1: unknown directive 'route' (segment, cut)");
}

TEST(Impairer, DelaysJittersDuplicatesAndReordersAsConfigured) {
  Impairer im(config("segment a b1\nsegment b b2 delay_ms=20 jitter_ms=10 dup=0.1 reorder=0.2 reorder_gap_ms=50\n"), 7,
              100000);
  const int n = 20000;
  double sum = 0, sum2 = 0, lo = 1e9, hi = 0;
  long long copies = 0, held = 0;
  for (int i = 0; i < n; ++i) {
    const double t = i * 1000.0;  // one at a time: each delay is measured alone
    im.arrive(0, t, "x", 1);
    for (const Due& d : im.takeDue(t + 999)) {
      const double delay = d.at_ms - t;
      copies++;
      if (delay >= 50 + 10) {  // held back: the gap on top of 20 +- 10
        held++;
        continue;
      }
      sum += delay, sum2 += delay * delay;
      lo = std::min(lo, delay), hi = std::max(hi, delay);
    }
  }
  const SegmentCounts& c = im.counts()[1];
  EXPECT_EQ(c.forwarded, copies);
  EXPECT_NEAR(static_cast<double>(c.duplicated) / n, 0.1, 0.01);
  EXPECT_EQ(c.reordered, held);
  EXPECT_NEAR(static_cast<double>(held) / static_cast<double>(copies), 0.2, 0.015);
  const double m = static_cast<double>(copies - held), mean = sum / m;
  EXPECT_NEAR(mean, 20, 0.3);
  EXPECT_NEAR(std::sqrt(sum2 / m - mean * mean), 10 / std::sqrt(3.0), 0.3);  // uniform in [10, 30]
  EXPECT_GE(lo, 10);
  EXPECT_LE(hi, 30);
  EXPECT_EQ(im.counts()[0].forwarded, 0);  // never back to the sender
  EXPECT_EQ(im.counts()[0].received, n);
}

TEST(Impairer, SameSeedSameSchedule) {
  const std::string text = "segment a b1\nsegment b b2 delay_ms=20 jitter_ms=10 dup=0.1 reorder=0.1\n";
  Impairer x(config(text), 3, 1000), y(config(text), 3, 1000), z(config(text), 4, 1000);
  for (int i = 0; i < 200; ++i) {
    x.arrive(0, i, "x", 1);
    y.arrive(0, i, "x", 1);
    z.arrive(0, i, "x", 1);
  }
  auto times = [](Impairer& im) {
    std::vector<double> t;
    for (const Due& d : im.takeDue(1e9)) t.push_back(d.at_ms);
    return t;
  };
  const auto tx = times(x);
  EXPECT_EQ(tx, times(y));
  EXPECT_NE(tx, times(z));
}

TEST(Impairer, CutsAndBoundedQueues) {
  Impairer im(config("segment a b1\nsegment b b2 delay_ms=1000\nsegment c b3\ncut a c\n"), 1, 10);
  for (int i = 0; i < 25; ++i) im.arrive(0, 0, "x", 1);
  EXPECT_EQ(im.counts()[2].cut, 25);
  EXPECT_EQ(im.counts()[1].overflow, 15);
  EXPECT_EQ(im.queued(), 10u);
  EXPECT_TRUE(im.takeDue(999).empty());
  EXPECT_EQ(im.takeDue(1000).size(), 10u);
  // Reconfigured: the cut is gone, the segments must stay.
  im.reconfigure(config("segment a b1\nsegment b b2\nsegment c b3\n"));
  im.arrive(0, 2000, "x", 1);
  EXPECT_EQ(im.takeDue(2000).size(), 2u);
  EXPECT_THROW(im.reconfigure(config("segment a b1\nsegment b b9\nsegment c b3\n")), InputError);
}

}  // namespace
}  // namespace grtc::impair
