// grtc-replay --video on the log of a real session: the state server, two
// workers and a coordinator with the console source in one process on a
// shared memq:// bus (inprocess_system.h); the test, as the console, asks for
// the reach at once on scenes/easy.xml. The log becomes a video (the library,
// and the real grtc-replay binary) whose frame count and duration ffprobe
// confirms, whose motion is the executed reach's, whose frames are alike
// during the planning pause and unlike across the execution; bad outputs
// are one-line errors with exit code 2.
#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>
#include <numeric>

#include "grtc/replay/session_replay.h"
#include "grtc/replay/session_video.h"
#include "grtc_msgs/action_t.hpp"
#include "simulator/video_test_util.h"
#include "system/inprocess_system.h"

namespace grtc {
namespace {

namespace fs = std::filesystem;

class SessionVideoTest : public test::InProcessSystem {
 protected:
  static void SetUpTestSuite() { log_ = new std::string; }
  static void TearDownTestSuite() {
    std::error_code ec;
    if (!log_->empty()) fs::remove_all(fs::path(*log_).parent_path(), ec);
    delete log_;
  }

  // One real session for the whole suite: a reach asked for at once.
  void SetUp() override {
    if (!log_->empty()) return;
    startSystem(std::string(GRTC_SOURCE_DIR) + "/scenes/easy.xml", "grtc_session_video");
    coordinator::CoordinatorConfig c;
    c.session.overall_time_s = 30;
    c.session.seed = 1;
    c.source = "console";
    c.session_id = "video";
    c.log_dir = dir_.string();
    c.min_workers = 2;
    c.system_wait_s = 10;
    startCoordinator(c);
    ASSERT_TRUE(runUntil([&] { return std::any_of(statuses_.begin(), statuses_.end(), [](const auto& s) { return s.state == "guidance"; }); }, 15));
    grtc_msgs::action_t a{};
    a.session_id = "video";
    a.action_id = 1;
    a.kind = grtc_msgs::action_t::KIND_REACH;
    a.guidance_s = 0.1;
    ASSERT_TRUE(test_bus_->publish(msg::channel::kAction, a));
    ASSERT_TRUE(runSession(30)) << "the session did not finish";
    ASSERT_TRUE(coordinator_->result().success) << coordinator_->result().failure_reason;
    const fs::path keep = fs::path(testing::TempDir()) / ("grtc_session_video_log_" + std::to_string(getpid()));
    fs::create_directories(keep);
    fs::copy_file(coordinator_->logPath(), keep / "session.lcmlog", fs::copy_options::overwrite_existing);
    *log_ = (keep / "session.lcmlog").string();
  }

  std::string out(const std::string& name) const { return (fs::path(*log_).parent_path() / name).string(); }

  static std::string* log_;
};
std::string* SessionVideoTest::log_ = nullptr;

TEST_F(SessionVideoTest, FramesAndDurationMatchTheSession) {
  const replay::SessionVideo v = replay::sessionVideo(*log_);
  EXPECT_EQ(v.executions, 1);
  EXPECT_EQ(v.skipped_executions, 0);
  // The motion shown is the reach the worker planned and the server executed.
  const replay::ReplayReport report = replay::replayLog(*log_);
  double reach_s = 0;
  for (const replay::RecordedRequest& r : report.requests)
    if (r.result && r.result->success && r.request.kind == grtc_msgs::plan_request_t::KIND_REACH)
      reach_s = std::accumulate(r.result->durations_s.begin(), r.result->durations_s.end(), 0.0);
  EXPECT_GT(reach_s, 1.0);
  EXPECT_NEAR(v.motion_s, reach_s, 1e-9);

  sim::VideoOptions o;
  o.fps = 10;
  o.speed = 4;
  o.view = sim::videoView(false, 480);
  const sim::VideoStats s = sim::writeVideo(v.scene, v.segments, out("session.mp4"), o);
  EXPECT_EQ(s.frames, sim::videoFrameCount(v.segments, o));
  // Start and end held 1.5 s each, the motion at 4x, at most 2 s for each of the two pauses.
  EXPECT_GE(s.duration_s, 3.0 + reach_s / 4 - 0.1);
  EXPECT_LE(s.duration_s, 3.0 + reach_s / 4 + 4.0 + 0.1);
  const test::Probe p = test::probe(out("session.mp4"));
  EXPECT_EQ(p.frames, s.frames);
  EXPECT_NEAR(p.duration_s, s.duration_s, 0.051);

  // Where each segment's frames are: everything before the execution (the
  // start, guidance, planning: this session's pauses last a fraction of a
  // second) is held, the execution moves the robot.
  long long at = 0, motion_first = -1, motion_last = -1, pause_first = 0, pause_last = -1;
  for (const sim::VideoSegment& seg : v.segments) {
    const long long n = sim::videoFrameCount({seg}, o);
    if (seg.kind == sim::VideoSegment::Kind::kMotion && motion_first < 0) {
      motion_first = at, motion_last = at + n - 1;
      pause_last = at - 1;
    }
    at += n;
  }
  EXPECT_GE(pause_last, 14) << "the start is held 1.5 s";
  ASSERT_GE(motion_first, 0);
  sim::FrameRenderer r(v.scene, o.view);
  const std::vector<test::Frame> frames = test::decode(out("session.mp4"), s.width, s.height);
  ASSERT_EQ(static_cast<long long>(frames.size()), s.frames);
  EXPECT_LT(test::changedPixels(frames[pause_first], frames[pause_last], s.width, r.worldBox()), 50);
  EXPECT_GT(test::changedPixels(frames[motion_first], frames[motion_last], s.width, r.worldBox()), 500);
}

int runReplay(const std::string& args, std::string& err, const std::string& env = "") {
  const std::string err_file = testing::TempDir() + "/grtc_session_video_err_" + std::to_string(getpid());
  const int status =
      std::system((env + GRTC_REPLAY_EXE + " " + args + " > /dev/null 2> " + err_file).c_str());
  err = test::run("cat " + err_file);
  std::remove(err_file.c_str());
  return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

TEST_F(SessionVideoTest, TheRealGrtcReplayWritesAGifWithProgressLines) {
  std::string err;
  ASSERT_EQ(runReplay(*log_ + " --video " + out("session.gif") + " --speed 8 --width 400", err), 0) << err;
  // Not a terminal: plain progress lines, the last one at 100 %.
  EXPECT_NE(err.find("(100 %)"), std::string::npos) << err;
  EXPECT_EQ(err.find('\r'), std::string::npos);
  const test::Probe p = test::probe(out("session.gif"));
  EXPECT_GT(p.frames, 30);
  EXPECT_LT(fs::file_size(out("session.gif")), 1'000'000u);
}

// --view 3d: MuJoCo's perspective view (headless GL) of the same session:
// the frames the layout makes, pictures that are not blank, and the motion.
TEST_F(SessionVideoTest, TheRealGrtcReplayWritesA3dVideo) {
  std::string err;
  ASSERT_EQ(runReplay(*log_ + " --video " + out("session_3d.mp4") + " --view 3d --speed 4 --width 320", err), 0)
      << err;
  const replay::SessionVideo v = replay::sessionVideo(*log_);
  sim::VideoOptions o;
  o.fps = 10;
  o.speed = 4;
  const test::Probe p = test::probe(out("session_3d.mp4"));
  EXPECT_EQ(p.frames, sim::videoFrameCount(v.segments, o));
  EXPECT_EQ(p.width, 320);
  EXPECT_EQ(p.height, 52 + 240) << "the caption band above a 4:3 picture";
  const std::vector<test::Frame> frames = test::decode(out("session_3d.mp4"), p.width, p.height);
  ASSERT_EQ(static_cast<long long>(frames.size()), p.frames);
  const std::array<int, 4> picture{0, 52, p.width, p.height};
  long long motion_first = -1, motion_last = -1, at = 0;
  for (const sim::VideoSegment& seg : v.segments) {
    const long long n = sim::videoFrameCount({seg}, o);
    if (seg.kind == sim::VideoSegment::Kind::kMotion && motion_first < 0) motion_first = at, motion_last = at + n - 1;
    at += n;
  }
  ASSERT_GE(motion_first, 0);
  for (const test::Frame& f : {frames.front(), frames.back()}) {
    double sum = 0, sum2 = 0;
    for (size_t i = 3 * 52 * static_cast<size_t>(p.width); i < f.size(); ++i) sum += f[i], sum2 += double(f[i]) * f[i];
    const double n = static_cast<double>(f.size() - 3 * 52 * static_cast<size_t>(p.width));
    EXPECT_GT(sum2 / n - (sum / n) * (sum / n), 500.0) << "a blank 3D frame";
  }
  EXPECT_GT(test::changedPixels(frames[motion_first], frames[motion_last], p.width, picture), 300);
}

TEST_F(SessionVideoTest, A3dVideoWithoutAGlContextIsAOneLineErrorWithExitCode2) {
  std::string err;
  EXPECT_EQ(runReplay(*log_ + " --video " + out("nogl.mp4") + " --view 3d", err,
                      "env GRTC_GL=egl LIBGL_DRIVERS_PATH=/nonexistent "),
            2);
  EXPECT_EQ(err.rfind("grtc-replay: no GL context for the 3D view (GRTC_GL=egl): ", 0), 0u) << err;
  EXPECT_EQ(std::count(err.begin(), err.end(), '\n'), 1) << err;
  EXPECT_FALSE(fs::exists(out("nogl.mp4")));
  EXPECT_FALSE(fs::exists(out("nogl.mp4.part")));
  EXPECT_EQ(runReplay(*log_ + " --video " + out("top.mp4") + " --no-shadows", err), 2);
  EXPECT_EQ(err, "grtc-replay: --no-shadows: only with --video OUT --view 3d\n");
}

TEST_F(SessionVideoTest, BadOutputsAreOneLineErrorsWithExitCode2) {
  std::string err;
  EXPECT_EQ(runReplay(*log_ + " --video " + out("v.webm"), err), 2);
  EXPECT_EQ(err, "grtc-replay: video output " + out("v.webm") + ": unknown extension '.webm' (use .mp4 or .gif)\n");
  EXPECT_EQ(runReplay(*log_ + " --video /nonexistent/v.mp4", err), 2);
  EXPECT_EQ(err, "grtc-replay: video output /nonexistent/v.mp4: cannot write (No such file or directory)\n");
  EXPECT_EQ(runReplay(*log_ + " --video " + out("w.mp4"), err, "env PATH=/nonexistent "), 2);
  EXPECT_EQ(err, "grtc-replay: video output " + out("w.mp4") +
                     ": the ffmpeg command is not on PATH (Debian package ffmpeg)\n");
  EXPECT_FALSE(fs::exists(out("w.mp4")));
  EXPECT_FALSE(fs::exists(out("w.mp4.part")));
}

}  // namespace
}  // namespace grtc
