// Videos in MuJoCo's 3D view (render3d/video3d.h) on a headless GL context:
// a held start, a real plan re-simulated on scenes/easy.xml and a held end,
// encoded by the real ffmpeg and read back: the frame count ffprobe counts is
// the layout's, the pictures are not blank, the caption band is written and
// the robot's motion shows while the held start does not change.
#include "grtc/render3d/video3d.h"

#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>

#include "grtc/sim/scene.h"
#include "grtc/sim/video.h"
#include "simulator/video_test_util.h"

namespace grtc::render3d {
namespace {

namespace fs = std::filesystem;

double variance(const test::Frame& f, size_t from) {
  double s = 0, s2 = 0;
  for (size_t i = from; i < f.size(); ++i) s += f[i], s2 += double(f[i]) * f[i];
  const double n = static_cast<double>(f.size() - from);
  return s2 / n - (s / n) * (s / n);
}

class Video3dTest : public ::testing::Test {
 protected:
  void SetUp() override {
    scene_ = sim::Scene::loadFile(std::string(GRTC_SOURCE_DIR) + "/scenes/easy.xml");
    sim::World w(scene_);
    const sim::Snapshot start = w.snapshot();
    dir_ = fs::path(testing::TempDir()) / ("grtc_video3d_" + std::to_string(getpid()));
    fs::create_directories(dir_);
    // 1 s held, 2 s of motion (the base backs off, then turns), 1 s held (video_test.cc's).
    sim::Timeline tl;
    tl.first = start;
    tl.start_label = "start";
    tl.marks = {{0.0, "planning", "action 0: push obj_1", 0, sim::TargetDisc{1.5, 0.1, 0.1}}};
    sim::Plan plan;
    plan.controls = {{-0.05, 0.0, 0.0}, {0.0, 0.0, 0.05}};
    plan.durations_s = {1.0, 1.0};
    sim::World scratch(scene_);
    const sim::Resimulation r = sim::resimulate(scratch, start, plan, [](const sim::World&) { return true; });
    ASSERT_TRUE(r.valid);
    tl.executions.push_back({5.0, 7.0, start, plan, "executing", r.final_state});
    tl.end_s = 8.0;
    tl.end_label = "end";
    segments_ = sim::layoutTimeline(tl, 1.0, 1.0);
    options_.fps = 10;
    // Small and without shadows: a frame costs a few ms in software GL.
    frames_ = std::make_shared<VideoFrames3d>(scene_, 320, nullptr, false);
    options_.frames = frames_;
  }
  void TearDown() override {
    std::error_code ec;
    if (!HasFailure()) fs::remove_all(dir_, ec);
  }

  std::shared_ptr<const sim::Scene> scene_;
  fs::path dir_;
  std::vector<sim::VideoSegment> segments_;
  sim::VideoOptions options_;
  std::shared_ptr<VideoFrames3d> frames_;
};

TEST_F(Video3dTest, Mp4HasTheLayoutsFramesAndTheyAreNotBlank) {
  SCOPED_TRACE(frames_->glDescription());
  const std::string out = (dir_ / "v3d.mp4").string();
  const sim::VideoStats s = sim::writeVideo(scene_, segments_, out, options_);
  EXPECT_EQ(s.frames, sim::videoFrameCount(segments_, options_));
  EXPECT_EQ(s.frames, 60);
  EXPECT_EQ(s.width, 320);
  EXPECT_EQ(s.height, VideoFrames3d::kCaptionBandPx + 240);
  const test::Probe p = test::probe(out);
  EXPECT_EQ(p.frames, 60);
  EXPECT_EQ(p.width, s.width);
  EXPECT_EQ(p.height, s.height);
  EXPECT_NEAR(p.duration_s, 6.0, 0.051);

  const std::vector<test::Frame> f = test::decode(out, s.width, s.height);
  ASSERT_EQ(f.size(), 60u);
  const size_t band = 3 * static_cast<size_t>(s.width) * VideoFrames3d::kCaptionBandPx;
  for (size_t i : {size_t{0}, size_t{25}, size_t{59}})
    EXPECT_GT(variance(f[i], band), 500.0) << "frame " << i << " looks blank";
  // The caption: dark text on the light band.
  long long dark = 0;
  for (size_t i = 0; i < band; i += 3) dark += f[0][i] < 90 && f[0][i + 1] < 90 && f[0][i + 2] < 90;
  EXPECT_GT(dark, 100) << "no caption text in the band";
  // Held start alike, the motion (frames 20..39) moves the robot.
  const std::array<int, 4> picture{0, VideoFrames3d::kCaptionBandPx, s.width, s.height};
  EXPECT_LT(test::changedPixels(f[0], f[8], s.width, picture), 50);
  EXPECT_GT(test::changedPixels(f[20], f[39], s.width, picture), 300);
}

TEST_F(Video3dTest, AGifTakesItsPaletteFromA3dFrame) {
  const std::string out = (dir_ / "v3d.gif").string();
  const sim::VideoStats s = sim::writeVideo(scene_, segments_, out, options_);
  const test::Probe p = test::probe(out);
  EXPECT_EQ(p.frames, s.frames);
  EXPECT_EQ(p.width, 320);
}

TEST(Video3d, ABadWidthIsRefused) {
  auto scene = sim::Scene::loadFile(std::string(GRTC_SOURCE_DIR) + "/scenes/easy.xml");
  EXPECT_THROW(VideoFrames3d(scene, 10), InputError);
}

}  // namespace
}  // namespace grtc::render3d
