// Physics facts the planners rely on.
#include <gtest/gtest.h>

#include "grtc/sim/world.h"
#include "support/test_scenes.h"

namespace grtc::sim {
namespace {

TEST(Physics, ZeroTwistChangesNothing) {
  World w(test::load(test::singleObjectSpec()));
  const Pose2 r0 = w.robotPose();
  std::vector<Pose2> o0;
  for (size_t i = 0; i < w.scene().objects().size(); ++i) o0.push_back(w.objectPose(int(i)));
  ASSERT_TRUE(w.applyTwist({0, 0, 0}, 2.0).valid());
  EXPECT_NEAR(w.robotPose().x, r0.x, 1e-6);
  EXPECT_NEAR(w.robotPose().y, r0.y, 1e-6);
  EXPECT_NEAR(w.robotPose().yaw, r0.yaw, 1e-6);
  for (size_t i = 0; i < o0.size(); ++i) {
    EXPECT_NEAR(w.objectPose(int(i)).x, o0[i].x, 1e-5);
    EXPECT_NEAR(w.objectPose(int(i)).y, o0[i].y, 1e-5);
  }
}

TEST(Physics, BaseFollowsTwist) {
  World w(test::load(test::singleObjectSpec()));
  const Pose2 r0 = w.robotPose();
  ASSERT_TRUE(w.applyTwist({0.05, -0.03, 0.02}, 1.0).valid());
  const Pose2 r1 = w.robotPose();
  EXPECT_NEAR(r1.x - r0.x, 0.05, 2e-3);
  EXPECT_NEAR(r1.y - r0.y, -0.03, 2e-3);
  EXPECT_NEAR(r1.yaw - r0.yaw, 0.02, 2e-3);
}

TEST(Physics, PushAlongXMovesObjectAlongX) {
  World w(test::load(test::easyReachSpec(0.2)));
  const int goal = w.scene().goalIndex();
  const Pose2 before = w.objectPose(goal);
  // Drive 0.4 m forward at 0.1 m/s: the cylinder enters the gap, meets the
  // palm after 0.215 m and is pushed from there.
  const RolloutResult r = w.applyTwist({0.1, 0, 0}, 4.0);
  ASSERT_TRUE(r.valid()) << violationName(r.violation);
  const Pose2 after = w.objectPose(goal);
  EXPECT_GT(after.x - before.x, 0.15);  // 0.4 m drive minus 0.215 m to the palm
  EXPECT_TRUE(w.goalReached());
  EXPECT_LT(std::abs(after.y - before.y), 0.02);
}

TEST(Physics, SnapshotRestoreIsBitExact) {
  World w(test::load(test::easyReachSpec(0.2)));
  ASSERT_TRUE(w.applyTwist({0.1, 0.01, 0.0}, 1.0).valid());
  const Snapshot s = w.snapshot();
  ASSERT_TRUE(w.applyTwist({0.08, -0.02, 0.01}, 1.5).valid());
  const Snapshot first = w.snapshot();
  w.restore(s);
  ASSERT_TRUE(w.applyTwist({0.08, -0.02, 0.01}, 1.5).valid());
  const Snapshot second = w.snapshot();
  ASSERT_EQ(first.size(), second.size());
  for (size_t i = 0; i < first.size(); ++i) EXPECT_EQ(first[i], second[i]) << "index " << i;
}

}  // namespace
}  // namespace grtc::sim
