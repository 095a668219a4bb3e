// The generated message types build and round-trip; a truncated buffer is refused.
#include <gtest/gtest.h>

#include <vector>

#include "grtc_msgs/header_t.hpp"

TEST(LcmTypes, HeaderRoundTrips) {
  grtc_msgs::header_t h;
  h.sender_id = "worker-test-1";
  h.seq = 42;
  h.utime = 1765537200000000;
  std::vector<uint8_t> buf(h.getEncodedSize());
  ASSERT_EQ(h.encode(buf.data(), 0, static_cast<int>(buf.size())), static_cast<int>(buf.size()));
  grtc_msgs::header_t back;
  ASSERT_EQ(back.decode(buf.data(), 0, static_cast<int>(buf.size())), static_cast<int>(buf.size()));
  EXPECT_EQ(back.sender_id, h.sender_id);
  EXPECT_EQ(back.seq, 42);
  EXPECT_EQ(back.utime, h.utime);
  EXPECT_LT(back.decode(buf.data(), 0, static_cast<int>(buf.size()) - 3), 0);
}
