// MuJoCo's 3D view on a headless GL context (GRTC_GL: auto): the picture is
// not blank and the objects are where the state says.
#include <gtest/gtest.h>
#include <mujoco/mujoco.h>

#include <cmath>
#include <filesystem>

#include "grtc/render3d/headless_gl.h"
#include "grtc/render3d/view3d.h"
#include "grtc/sim/scene.h"
#include "grtc/sim/world.h"

namespace grtc::render3d {
namespace {

bool isGoalGreen(const std::array<uint8_t, 3>& c) { return c[1] > c[0] + 30 && c[1] > c[2] + 30; }
bool isOtherOrange(const std::array<uint8_t, 3>& c) { return c[0] > c[1] + 20 && c[1] > c[2]; }

double variance(const Image& img) {
  double s = 0, s2 = 0;
  for (uint8_t v : img.rgb) s += v, s2 += double(v) * v;
  const double n = static_cast<double>(img.rgb.size());
  return s2 / n - (s / n) * (s / n);
}

// Where the top of an object's cylinder appears: seen from above, its lid
// is the part no neighbour in front can hide.
std::array<double, 2> lidPixel(const SceneRenderer3d& r, const sim::World& w, const sim::MovableObject& o) {
  const mjtNum* q = w.data()->qpos + o.qpos_adr;
  return r.project({q[0], q[1], q[2] + 0.8 * o.half_height_m});
}

class View3dTest : public ::testing::Test {
 protected:
  static void SetUpTestSuite() { gl_ = HeadlessGl::create().release(); }
  static void TearDownTestSuite() { delete gl_; }
  static HeadlessGl* gl_;
  std::shared_ptr<const sim::Scene> scene_ =
      sim::Scene::loadFile(std::string(GRTC_SOURCE_DIR) + "/scenes/bench/scene_02.xml");
  // Small and without shadows: the test's frames cost a few ms in software GL.
  View3dOptions small_{320, 240, false, 0, ""};
};
HeadlessGl* View3dTest::gl_ = nullptr;

TEST_F(View3dTest, AFrameIsNotBlank) {
  SCOPED_TRACE(gl_->describe());
  sim::World world(scene_);
  SceneRenderer3d r(*scene_, small_);
  const Image img = r.render(world.data(), Camera3d::shelfFromRobot(*scene_));
  ASSERT_EQ(img.width, 320);
  ASSERT_EQ(img.height, 240);
  EXPECT_GT(variance(img), 500.0);
}

TEST_F(View3dTest, TheGoalIsDrawnWhereTheStateHasIt) {
  sim::World world(scene_);
  SceneRenderer3d r(*scene_, small_);
  const Camera3d cam = Camera3d::shelfFromRobot(*scene_);
  Image img = r.render(world.data(), cam);
  const sim::MovableObject& goal = scene_->goal();
  const auto at = lidPixel(r, world, goal);
  ASSERT_GE(at[0], 0);
  ASSERT_LT(at[0], img.width);
  ASSERT_GE(at[1], 0);
  ASSERT_LT(at[1], img.height);
  EXPECT_TRUE(isGoalGreen(img.at(int(at[0]), int(at[1]))));
  int orange = 0;
  for (const sim::MovableObject& o : scene_->objects()) {
    if (o.is_goal) continue;
    const auto p = lidPixel(r, world, o);
    orange += isOtherOrange(img.at(int(p[0]), int(p[1])));
  }
  EXPECT_GE(orange, int(scene_->objects().size()) - 2) << "most other objects' lids are orange";

  // The goal moved to the middle of the shelf's front half, clear of every
  // other object: the green moves with it.
  const sim::ShelfInterior& s = scene_->shelf();
  const double x = s.x_min + 0.06, y = 0.5 * (s.y_min + s.y_max);
  for (const sim::MovableObject& o : scene_->objects()) {
    if (o.is_goal) continue;
    ASSERT_GT(std::hypot(world.data()->qpos[o.qpos_adr] - x, world.data()->qpos[o.qpos_adr + 1] - y), 0.09);
  }
  world.data()->qpos[goal.qpos_adr] = x;
  world.data()->qpos[goal.qpos_adr + 1] = y;
  mj_forward(world.model(), world.data());
  img = r.render(world.data(), cam);
  const auto moved = lidPixel(r, world, goal);
  EXPECT_TRUE(isGoalGreen(img.at(int(moved[0]), int(moved[1]))));
  EXPECT_FALSE(isGoalGreen(img.at(int(at[0]), int(at[1])))) << "no green left where the goal was";
}

TEST_F(View3dTest, WritesAPng) {
  sim::World world(scene_);
  const auto path = std::filesystem::temp_directory_path() / "grtc_view3d_test.png";
  std::filesystem::remove(path);
  SceneRenderer3d r(*scene_, small_);
  writePng(r.render(world.data(), Camera3d::shelfFromRobot(*scene_)), path.string());
  EXPECT_GT(std::filesystem::file_size(path), 2000u);
  EXPECT_THROW(writePng(r.render(world.data(), Camera3d::shelfFromRobot(*scene_)), "/nonexistent/dir/x.png"),
               InputError);
  EXPECT_THROW(SceneRenderer3d(*scene_, View3dOptions{8, 8, false, 0, ""}), InputError);
}

}  // namespace
}  // namespace grtc::render3d
