// The fake clock moves only when told, steady and wall time together.
#include <gtest/gtest.h>

#include "grtc/common/clock.h"

namespace grtc {
namespace {

TEST(FakeClock, MovesOnlyWhenAdvanced) {
  FakeClock clock;
  const Clock::time_point t0 = clock.now();
  const int64_t w0 = clock.wallUtime();
  EXPECT_EQ(clock.now(), t0);
  clock.advanceSeconds(1.25);
  EXPECT_DOUBLE_EQ(secondsSince(clock, t0), 1.25);
  EXPECT_EQ(clock.wallUtime() - w0, 1250000);
  EXPECT_GT(t0.time_since_epoch().count(), 0);  // not the zero "never" value
}

TEST(Clock, AfterAndSecondsBetween) {
  FakeClock clock;
  const Clock::time_point t = after(clock.now(), 0.5);
  EXPECT_DOUBLE_EQ(secondsBetween(clock.now(), t), 0.5);
  EXPECT_DOUBLE_EQ(secondsBetween(t, clock.now()), -0.5);
}

TEST(SystemClock, IsMonotonicAndNearTheWallClock) {
  const Clock& c = systemClock();
  const Clock::time_point a = c.now(), b = c.now();
  EXPECT_LE(a, b);
  EXPECT_GT(c.wallUtime(), 1767225600000000 - 86400000000LL * 400);  // after late 2024
}

}  // namespace
}  // namespace grtc
