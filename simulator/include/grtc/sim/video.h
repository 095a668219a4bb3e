// Videos of what happened in a world: segments of held pictures and of plans
// re-simulated frame by frame, drawn top-down like renderScene (FrameRenderer)
// and encoded by the ffmpeg command (Debian's ffmpeg package), which reads
// raw RGB frames from a pipe. .mp4 is H.264; .gif takes its palette from a
// picture of the first state with a target disc and a trail drawn in.
//
// The output appears only when the video is complete: ffmpeg writes
// "<out>.part", renamed at the end and removed on any failure.
#pragma once

#include <cstdint>
#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "grtc/sim/plan.h"
#include "grtc/sim/scene_render.h"

namespace grtc::sim {

enum class VideoFormat { kMp4, kGif };

/// What a video needs, checked before any work: a .mp4 or .gif name, the
/// ffmpeg command on PATH, a place the file can be written. Throws
/// InputError with one line naming the problem.
VideoFormat checkVideoOutput(const std::string& out_path);

struct VideoSegment {
  /// kHold: `state` shown for `video_s` seconds. kMotion: `plan` re-simulated
  /// from `state` step by step (World::applyTwistUntil, as executed), shown
  /// for its total duration / VideoOptions::speed.
  enum class Kind { kHold, kMotion };
  Kind kind = Kind::kHold;
  Snapshot state;
  Plan plan;
  double video_s = 0.0;  ///< kHold only
  /// The session clock at the segment's start and end: the caption's time
  /// runs linearly between them (a shortened pause runs fast).
  double t0_s = 0.0, t1_s = 0.0;
  std::string label;   ///< caption line 1, after the time: "planning the approach"
  std::string detail;  ///< caption line 2: the action, the last outcome
  std::optional<TargetDisc> target;
  bool clear_trail = false;  ///< the gripper's trail starts again here (a new action)
};

/// What draws a video's frames. The default is the top-down picture of
/// VideoOptions::view (FrameRenderer); grtc_render3d's VideoFrames3d draws
/// MuJoCo's 3D view, so that this library needs no GL.
class VideoFrameSource {
 public:
  virtual ~VideoFrameSource() = default;
  /// Even numbers (what video encoders accept), fixed for the source's life.
  virtual int width() const = 0;
  virtual int height() const = 0;
  /// `state` (a Snapshot of the scene) with `opts`' caption, trail and
  /// target (its view and path are the top-down picture's own): rows top to
  /// bottom, 3 bytes (R, G, B) each.
  virtual const std::vector<uint8_t>& render(const Snapshot& state, const RenderOptions& opts) = 0;
  /// The last frame as a PNG (a GIF's palette is made from one); throws
  /// InputError when it cannot be written.
  virtual void writePng(const std::string& path) const = 0;
};

struct VideoProgress {
  long long frame = 0, frames = 0;  ///< frames written so far, of all
  double elapsed_s = 0.0;           ///< wall clock since the first frame
};
using VideoProgressFn = std::function<void(const VideoProgress&)>;

struct VideoOptions {
  double fps = 10.0;
  double speed = 1.0;  ///< motion plays this many times faster than it ran
  RenderView view = RenderView{-0.45, 1.85, -0.55, 0.55, 380.0};  ///< the full view, 960 px wide
  VideoProgressFn progress;  ///< optional: after every frame
  /// Optional: draws the frames instead of the top-down picture of `view`.
  std::shared_ptr<VideoFrameSource> frames;
};

struct VideoStats {
  long long frames = 0;
  double duration_s = 0.0;  ///< frames / fps
  int width = 0, height = 0;
  double motion_s = 0.0;    ///< re-simulated motion in the video (before the speed-up)
  double wall_s = 0.0;      ///< simulating, drawing and encoding
};

/// Throws InputError for bad options (fps, speed), a failed re-simulation
/// start state of the wrong size, or when ffmpeg fails (its last message).
VideoStats writeVideo(const std::shared_ptr<const Scene>& scene, const std::vector<VideoSegment>& segments,
                      const std::string& out_path, const VideoOptions& options);

/// What a session did, for layoutTimeline: phases (marks) and executions
/// on the session's clock.
struct TimelineMark {
  double t_s = 0.0;     ///< in force from here until the next mark
  std::string phase;    ///< caption words: "planning the approach"
  std::string detail;   ///< caption line 2: the action, the last outcome
  int action = -1;      ///< the gripper's trail starts again when this changes
  std::optional<TargetDisc> target;
};
struct TimelineExecution {
  double t0_s = 0.0, t1_s = 0.0;  ///< sent, reported done
  Snapshot start;
  Plan plan;
  std::string label;  ///< "action 1: approach+push (failed: ...)"
  Snapshot after;     ///< the state reported afterwards (empty: the start's)
};
struct Timeline {
  Snapshot first;
  std::string start_label;
  std::vector<TimelineMark> marks;            ///< in time order
  std::vector<TimelineExecution> executions;  ///< in time order
  double end_s = 0.0;
  Snapshot last;  ///< empty: the state after the last execution
  std::string end_label;
};

/// The video of a timeline: the first state held for hold_s, each execution
/// in motion, the time between executions held on the state the world was
/// in, phase by phase, the whole pause shortened to at most max_pause_s
/// (labelled with each phase's real length), the last state held for hold_s.
std::vector<VideoSegment> layoutTimeline(const Timeline& timeline, double max_pause_s, double hold_s);

/// How many frames writeVideo makes of `segments` (for checks and tests).
long long videoFrameCount(const std::vector<VideoSegment>& segments, const VideoOptions& options);

/// A progress printer for stderr: on a terminal one line updated in place
/// (ended by a newline after the last frame), otherwise a plain line every 10 %.
VideoProgressFn videoProgressLine(const std::string& out_path, bool terminal);

/// The full view at `width_px` pixels wide (and the shelf view: `shelf`).
RenderView videoView(bool shelf, int width_px);

}  // namespace grtc::sim
