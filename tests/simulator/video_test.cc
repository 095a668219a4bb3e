// Videos (sim/video.h) of a held start, a real plan re-simulated on
// scenes/easy.xml and a held end, encoded by the real ffmpeg and read back
// with ffprobe and ffmpeg: frame count and duration as laid out, frames
// alike where nothing moved and unlike where the robot did; the errors a
// user can make (extension, no ffmpeg, an output that cannot be written).
#include "simulator/video_test_util.h"

#include <gtest/gtest.h>
#include <stdlib.h>

#include <filesystem>
#include <fstream>

#include "grtc/common/errors.h"
#include "grtc/sim/scene.h"
#include "grtc/sim/video.h"

namespace grtc::sim {
namespace {

namespace fs = std::filesystem;

class VideoTest : public ::testing::Test {
 protected:
  void SetUp() override {
    scene_ = Scene::loadFile(std::string(GRTC_SOURCE_DIR) + "/scenes/easy.xml");
    World w(scene_);
    start_ = w.snapshot();
    dir_ = fs::path(testing::TempDir()) / ("grtc_video_" + std::to_string(getpid()));
    fs::create_directories(dir_);
    // 1 s held, 2 s of motion (the base backs off, then turns), 1 s held.
    Timeline tl;
    tl.first = start_;
    tl.start_label = "start";
    tl.marks = {{0.0, "planning", "action 0: push obj_1", 0, TargetDisc{1.5, 0.1, 0.1}}};
    plan_.controls = {{-0.05, 0.0, 0.0}, {0.0, 0.0, 0.05}};
    plan_.durations_s = {1.0, 1.0};
    World sim(scene_);
    const Resimulation r = resimulate(sim, start_, plan_, [](const World&) { return true; });
    ASSERT_TRUE(r.valid);
    tl.executions.push_back({5.0, 7.0, start_, plan_, "executing", r.final_state});
    tl.end_s = 8.0;
    tl.end_label = "end";
    segments_ = layoutTimeline(tl, 1.0, 1.0);
    options_.fps = 10;
    options_.view = videoView(false, 480);
  }
  void TearDown() override {
    std::error_code ec;
    if (!HasFailure()) fs::remove_all(dir_, ec);
  }

  std::shared_ptr<const Scene> scene_;
  Snapshot start_;
  Plan plan_;
  fs::path dir_;
  std::vector<VideoSegment> segments_;
  VideoOptions options_;
};

TEST_F(VideoTest, LayoutHoldsShortensPausesAndMoves) {
  // start 1 s, the 5 s pause shown in 1 s, 2 s of motion, the 1 s pause (not shortened), end 1 s.
  ASSERT_EQ(segments_.size(), 5u);
  EXPECT_EQ(segments_[0].kind, VideoSegment::Kind::kHold);
  EXPECT_DOUBLE_EQ(segments_[1].video_s, 1.0);
  EXPECT_NE(segments_[1].label.find("5.0 s, shortened"), std::string::npos) << segments_[1].label;
  EXPECT_EQ(segments_[2].kind, VideoSegment::Kind::kMotion);
  EXPECT_NE(segments_[3].label.find("1.0 s)"), std::string::npos) << segments_[3].label;
  ASSERT_TRUE(segments_[2].target.has_value());
  EXPECT_EQ(videoFrameCount(segments_, options_), 60);
}

TEST_F(VideoTest, Mp4FramesAndDurationMatchAndFramesDifferOnlyWhereTheWorldMoved) {
  const std::string out = (dir_ / "v.mp4").string();
  std::vector<VideoProgress> progress;
  options_.progress = [&](const VideoProgress& p) { progress.push_back(p); };
  const VideoStats s = writeVideo(scene_, segments_, out, options_);
  EXPECT_EQ(s.frames, 60);
  EXPECT_DOUBLE_EQ(s.duration_s, 6.0);
  EXPECT_NEAR(s.motion_s, 2.0, 1e-9);
  ASSERT_EQ(progress.size(), 60u);
  EXPECT_EQ(progress.back().frame, 60);
  EXPECT_FALSE(fs::exists(out + ".part"));

  const test::Probe p = test::probe(out);
  EXPECT_EQ(p.frames, 60);
  EXPECT_NEAR(p.duration_s, 6.0, 0.051);
  EXPECT_EQ(p.width, s.width);

  FrameRenderer r(scene_, options_.view);
  const std::vector<test::Frame> frames = test::decode(out, s.width, s.height);
  ASSERT_EQ(frames.size(), 60u);
  const auto box = r.worldBox();
  // Frames 0-19: held (start, the pause); 20-39: the motion; 40-59: held at the end.
  EXPECT_LT(test::changedPixels(frames[0], frames[19], s.width, box), 50) << "the world did not move";
  EXPECT_LT(test::changedPixels(frames[40], frames[59], s.width, box), 50) << "the world did not move";
  EXPECT_GT(test::changedPixels(frames[20], frames[39], s.width, box), 500) << "the robot moved";
  EXPECT_GT(test::changedPixels(frames[21], frames[22], s.width, box), 20) << "the robot moves every frame";
}

TEST_F(VideoTest, GifFramesAreExactlyEqualWhereNothingMoved) {
  const std::string out = (dir_ / "v.gif").string();
  const VideoStats s = writeVideo(scene_, segments_, out, options_);
  FrameRenderer r(scene_, options_.view);
  const std::vector<test::Frame> frames = test::decode(out, s.width, s.height);
  ASSERT_EQ(frames.size(), 60u);
  EXPECT_EQ(test::changedPixels(frames[1], frames[18], s.width, r.worldBox()), 0);
  EXPECT_GT(test::changedPixels(frames[20], frames[39], s.width, r.worldBox()), 500);
  EXPECT_LT(fs::file_size(out), 1'000'000u);
}

TEST_F(VideoTest, UserErrorsAreOneLineAndLoseNothing) {
  auto message = [&](const std::string& out) {
    try {
      writeVideo(scene_, segments_, out, options_);
    } catch (const InputError& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  EXPECT_NE(message((dir_ / "v.avi").string()).find("unknown extension '.avi' (use .mp4 or .gif)"), std::string::npos);
  EXPECT_NE(message((dir_ / "no_dir" / "v.mp4").string()).find("cannot write (No such file or directory)"),
            std::string::npos);
  // An existing video is kept when the new one cannot be made.
  const std::string kept = (dir_ / "kept.mp4").string();
  std::ofstream(kept) << "old";
  const std::string path = getenv("PATH");
  setenv("PATH", dir_.c_str(), 1);
  const std::string no_ffmpeg = message(kept);
  setenv("PATH", path.c_str(), 1);
  EXPECT_NE(no_ffmpeg.find("the ffmpeg command is not on PATH"), std::string::npos) << no_ffmpeg;
  EXPECT_EQ(fs::file_size(kept), 3u);
  options_.speed = 0;
  EXPECT_NE(message((dir_ / "v.mp4").string()).find("--speed must be a positive number"), std::string::npos);
}

}  // namespace
}  // namespace grtc::sim
