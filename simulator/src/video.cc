#include "grtc/sim/video.h"

#include <fcntl.h>
#include <fmt/format.h>
#include <signal.h>
#include <unistd.h>

#include <algorithm>
#include <cctype>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <stdexcept>

#include "ffmpeg_pipe.h"
#include "grtc/common/errors.h"

namespace grtc::sim {
namespace {

namespace fs = std::filesystem;

std::string partPath(const std::string& out) { return out + ".part"; }

// Frame i shows video time i / fps; a segment gets the frames whose times
// fall in its span, counted from cumulative times so that rounding never
// adds up over many segments.
std::vector<long long> firstFrames(const std::vector<VideoSegment>& segments, const VideoOptions& o) {
  std::vector<long long> first;
  double t = 0.0;
  for (const VideoSegment& s : segments) {
    first.push_back(std::llround(t * o.fps));
    t += s.kind == VideoSegment::Kind::kHold ? s.video_s : s.plan.totalDuration() / o.speed;
  }
  first.push_back(std::llround(t * o.fps));
  return first;
}

void checkOptions(const VideoOptions& o) {
  if (!(o.fps >= 1 && o.fps <= 60)) throw InputError(fmt::format("video: --fps must be in [1, 60], got {:g}", o.fps));
  if (!(o.speed > 0 && std::isfinite(o.speed)))
    throw InputError(fmt::format("video: --speed must be a positive number, got {:g}", o.speed));
}

// A broken pipe is an error to report (ffmpeg's last message), not a reason to die.
class IgnoreSigpipe {
 public:
  IgnoreSigpipe() {
    struct sigaction ignore {};
    ignore.sa_handler = SIG_IGN;
    sigaction(SIGPIPE, &ignore, &old_);
  }
  ~IgnoreSigpipe() { sigaction(SIGPIPE, &old_, nullptr); }
  IgnoreSigpipe(const IgnoreSigpipe&) = delete;
  IgnoreSigpipe& operator=(const IgnoreSigpipe&) = delete;

 private:
  struct sigaction old_ {};
};

/// Removes the partial output unless the video was completed.
struct PartFile {
  std::string path;
  bool keep = false;
  ~PartFile() {
    std::error_code ec;
    if (!keep) fs::remove(path, ec);
  }
};

std::string caption1(const VideoSegment& s, double t, double motion_s, const VideoOptions& o) {
  std::string line = fmt::format("t {:.1f} s  {}", t, s.label);
  if (s.kind == VideoSegment::Kind::kMotion)
    line += fmt::format("  (motion {:.1f} of {:.1f} s{})", motion_s, s.plan.totalDuration(),
                        o.speed == 1.0 ? "" : fmt::format(", x{:g}", o.speed));
  return line;
}

// The default frames: the top-down picture.
class TopDownFrames : public VideoFrameSource {
 public:
  TopDownFrames(const std::shared_ptr<const Scene>& scene, const RenderView& view) : renderer_(scene, view) {}
  int width() const override { return renderer_.width(); }
  int height() const override { return renderer_.height(); }
  const std::vector<uint8_t>& render(const Snapshot& state, const RenderOptions& opts) override {
    return renderer_.render(state, opts);
  }
  void writePng(const std::string& path) const override { renderer_.writePng(path); }

 private:
  FrameRenderer renderer_;
};

class FrameWriter {
 public:
  FrameWriter(const std::shared_ptr<const Scene>& scene, const VideoOptions& o, long long frames)
      : renderer_(o.frames ? o.frames : std::make_shared<TopDownFrames>(scene, o.view)),
        options_(o),
        frames_(frames),
        start_(std::chrono::steady_clock::now()) {}

  VideoFrameSource& renderer() { return *renderer_; }
  void attach(detail::FfmpegPipe* pipe) { pipe_ = pipe; }

  void frame(const VideoSegment& s, const Snapshot& state, double u, double motion_s, const Pose2& gripper) {
    trail_.push_back({gripper.x, gripper.y});
    RenderOptions ro;
    const double span = s.kind == VideoSegment::Kind::kHold ? s.video_s : s.plan.totalDuration() / options_.speed;
    const double t = s.t0_s + (span > 0 ? (s.t1_s - s.t0_s) * std::clamp(u / span, 0.0, 1.0) : 0.0);
    ro.caption = {caption1(s, t, motion_s, options_), s.detail};
    ro.trail = trail_;
    ro.target = s.target;
    const std::vector<uint8_t>& rgb = renderer_->render(state, ro);
    if (rgb.size() != 3 * static_cast<size_t>(renderer_->width()) * static_cast<size_t>(renderer_->height()))
      throw std::logic_error("video: a frame of the wrong size");
    pipe_->write(rgb);
    ++written_;
    if (options_.progress)
      options_.progress({written_, frames_,
                         std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count()});
  }
  void clearTrail() { trail_.clear(); }
  long long written() const { return written_; }
  double elapsed() const { return std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count(); }

 private:
  std::shared_ptr<VideoFrameSource> renderer_;
  const VideoOptions& options_;
  long long frames_;
  std::chrono::steady_clock::time_point start_;
  detail::FfmpegPipe* pipe_ = nullptr;
  std::vector<std::array<double, 2>> trail_;
  long long written_ = 0;
};

// A segment's frames: held, or along its plan as the executor ran it.
// Frame i of a segment shows i / fps into it (within half a frame of the
// cumulative clock firstFrames counts by).
double writeSegment(FrameWriter& out, World& world, const VideoSegment& s, long long count, const VideoOptions& o) {
  if (s.clear_trail) out.clearTrail();
  auto localTime = [&](long long i) { return static_cast<double>(i) / o.fps; };
  world.restore(s.state);
  if (s.kind == VideoSegment::Kind::kHold) {
    for (long long i = 0; i < count; ++i) out.frame(s, s.state, localTime(i), 0.0, world.gripperPose());
    return 0.0;
  }
  // Frame i shows the first physics step at or after motion time u_i * speed.
  const double t_start = world.data()->time;
  long long next = 0;
  auto due = [&](const World& w) {
    const double elapsed = w.data()->time - t_start;
    while (next < count && elapsed + 1e-9 >= localTime(next) * o.speed) {
      out.frame(s, w.snapshot(), localTime(next), elapsed, w.gripperPose());
      ++next;
    }
    return false;
  };
  if (count > 0) due(world);
  for (size_t c = 0; c < s.plan.controls.size() && next < count; ++c) {
    const RolloutResult r = world.applyTwistUntil(s.plan.controls[c], s.plan.durations_s[c], due);
    if (!r.valid()) break;  // the executor stopped here too: the rest of the segment holds this state
  }
  const double moved = world.data()->time - t_start;
  while (next < count) {
    out.frame(s, world.snapshot(), localTime(next), moved, world.gripperPose());
    ++next;
  }
  return moved;
}

// The GIF's palette source: the first state with a target disc and a trail,
// so that their colours are in the palette before they first appear.
std::string paletteSource(VideoFrameSource& renderer, const VideoSegment& first, const fs::path& dir) {
  const std::string path = (dir / fmt::format("grtc-palette-{}.png", getpid())).string();
  RenderOptions ro;
  ro.caption = {"t 0.0 s", "palette"};
  ro.target = TargetDisc{1.4, 0.0, 0.1};
  ro.trail = {{0.2, 0.1}, {1.0, 0.2}, {1.3, -0.2}};
  renderer.render(first.state, ro);
  renderer.writePng(path);
  return path;
}

}  // namespace

VideoFormat checkVideoOutput(const std::string& out_path) {
  std::string ext = fs::path(out_path).extension().string();
  for (char& c : ext) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  if (ext != ".mp4" && ext != ".gif")
    throw InputError(fmt::format("video output {}: unknown extension '{}' (use .mp4 or .gif)", out_path,
                                 ext.empty() ? "(none)" : ext));
  if (detail::findOnPath("ffmpeg").empty())
    throw InputError(fmt::format("video output {}: the ffmpeg command is not on PATH (Debian package ffmpeg)",
                                 out_path));
  std::error_code ec;
  if (fs::is_directory(out_path, ec)) throw InputError(fmt::format("video output {}: is a directory", out_path));
  // The very file ffmpeg will write, tried now: nothing is planned or read for a video that cannot be kept.
  const std::string part = partPath(out_path);
  const int fd = open(part.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
  if (fd < 0) throw InputError(fmt::format("video output {}: cannot write ({})", out_path, std::strerror(errno)));
  close(fd);
  fs::remove(part, ec);
  return ext == ".mp4" ? VideoFormat::kMp4 : VideoFormat::kGif;
}

long long videoFrameCount(const std::vector<VideoSegment>& segments, const VideoOptions& options) {
  return firstFrames(segments, options).back();
}

RenderView videoView(bool shelf, int width_px) {
  RenderView v = shelf ? RenderView::shelf() : RenderView::full();
  constexpr double kMargins = 94;  // scene_render.cc: left and right margins
  v.pixels_per_m = std::max(1.0, (width_px - kMargins) / (v.x_max - v.x_min));
  return v;
}

VideoStats writeVideo(const std::shared_ptr<const Scene>& scene, const std::vector<VideoSegment>& segments,
                      const std::string& out_path, const VideoOptions& options) {
  checkOptions(options);
  const VideoFormat format = checkVideoOutput(out_path);
  if (segments.empty()) throw InputError(fmt::format("video output {}: nothing to show", out_path));
  for (const VideoSegment& s : segments) {
    if (s.state.size() != static_cast<size_t>(scene->snapshotSize()))
      throw InputError(fmt::format("video: a state of {} numbers, scene {} has {}", s.state.size(), scene->label(),
                                   scene->snapshotSize()));
    if (s.plan.controls.size() != s.plan.durations_s.size())
      throw InputError("video: a plan with different numbers of controls and durations");
  }
  const std::vector<long long> first = firstFrames(segments, options);
  VideoStats stats;
  stats.frames = first.back();
  stats.duration_s = static_cast<double>(stats.frames) / options.fps;

  IgnoreSigpipe sigpipe;
  PartFile part{partPath(out_path)};
  FrameWriter out(scene, options, stats.frames);
  stats.width = out.renderer().width();
  stats.height = out.renderer().height();
  std::string palette;
  if (format == VideoFormat::kGif) palette = paletteSource(out.renderer(), segments.front(), fs::temp_directory_path());
  struct RemovePalette {
    const std::string& path;
    ~RemovePalette() {
      std::error_code ec;
      if (!path.empty()) fs::remove(path, ec);
    }
  } remove_palette{palette};

  detail::FfmpegPipe pipe(format, part.path, stats.width, stats.height, options.fps, palette);
  out.attach(&pipe);
  World world(scene);
  for (size_t i = 0; i < segments.size(); ++i)
    stats.motion_s += writeSegment(out, world, segments[i], first[i + 1] - first[i], options);
  pipe.finish();
  std::error_code ec;
  fs::rename(part.path, out_path, ec);
  if (ec) throw InputError(fmt::format("video output {}: cannot write ({})", out_path, ec.message()));
  part.keep = true;
  stats.wall_s = out.elapsed();
  return stats;
}

VideoProgressFn videoProgressLine(const std::string& out_path, bool terminal) {
  auto last_decile = std::make_shared<long long>(-1);
  return [out_path, terminal, last_decile](const VideoProgress& p) {
    const double pct = p.frames > 0 ? 100.0 * static_cast<double>(p.frame) / static_cast<double>(p.frames) : 100.0;
    const std::string line = fmt::format("video {}: frame {} of {} ({:.0f} %), {:.1f} s", out_path, p.frame,
                                         p.frames, pct, p.elapsed_s);
    if (terminal) {
      // Redrawn every 5th frame: a terminal line per frame would cost more than the frame.
      if (p.frame % 5 == 0 || p.frame == p.frames) fmt::print(stderr, "\r{}\x1b[K{}", line, p.frame == p.frames ? "\n" : "");
      return;
    }
    const long long decile = p.frames > 0 ? p.frame * 10 / p.frames : 10;
    if (decile != *last_decile) {
      *last_decile = decile;
      fmt::print(stderr, "{}\n", line);
    }
  };
}

}  // namespace grtc::sim
