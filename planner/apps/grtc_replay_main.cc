// grtc-replay: read a session's LCM log: its timeline, per-channel statistics,
// and (--replan) re-solve every successful planning request from its seed and
// compare the plans bit for bit; --table: the paper's Table I over many logs.
#include <CLI/CLI.hpp>
#include <fmt/format.h>

#include <algorithm>
#include <unistd.h>

#include <cstdio>
#include <filesystem>
#include <memory>

#include "grtc/common/errors.h"
#include "grtc/common/tool_main.h"
#include "grtc/messaging/auth.h"
#include "grtc/replay/session_replay.h"
#include "grtc/replay/session_table.h"
#include "grtc/render3d/headless_gl.h"
#include "grtc/render3d/video3d.h"
#include "grtc/replay/session_video.h"

namespace {

using namespace grtc;

struct Options {
  std::vector<std::string> logs;
  bool replan = false;
  bool stats = false;
  bool json = false;
  bool table = false;
  std::string by = "source";
  double time_factor = 1.0;
  std::string video;
  double speed = 1.0, fps = 10.0, max_pause_s = 2.0;
  std::string view = "full";
  int width = 960;
  bool no_shadows = false;
  std::string key_file;  ///< --key: check every event's tag with the lab key
};

// --video: the session drawn as it happened (replay/session_video.h), then
// the usual summary line.
// `gl`: with --view 3d, the context made before the log was read.
int runVideo(const Options& opt, const replay::ReplayReport& report, std::unique_ptr<render3d::HeadlessGl> gl) {
  const replay::SessionVideo v = replay::sessionVideo(opt.logs[0], {opt.max_pause_s, 1.5});
  sim::VideoOptions vo;
  vo.fps = opt.fps;
  vo.speed = opt.speed;
  vo.view = sim::videoView(opt.view == "shelf", opt.width);
  if (opt.view == "3d")
    vo.frames = std::make_shared<render3d::VideoFrames3d>(v.scene, opt.width, std::move(gl), !opt.no_shadows);
  vo.progress = sim::videoProgressLine(opt.video, isatty(fileno(stderr)));
  const sim::VideoStats s = sim::writeVideo(v.scene, v.segments, opt.video, vo);
  fmt::print("video {}: {} frames at {:g} fps, {:.1f} s ({}x{}); session {:.1f} s, {} executions ({:.1f} s of motion{}{}); "
             "made in {:.1f} s\n",
             opt.video, s.frames, opt.fps, s.duration_s, s.width, s.height, v.session_s, v.executions, v.motion_s,
             opt.speed == 1.0 ? "" : fmt::format(", shown x{:g}", opt.speed),
             v.skipped_executions ? fmt::format(", {} not shown: refused or no start state", v.skipped_executions) : "",
             s.wall_s);
  fmt::print("{}\n", replay::summaryLine(report));
  return kExitOk;
}

// --table: one row per log, then the aggregate. A missing file is bad input;
// a file that is there but cannot be read as a log, or holds no final status,
// is listed with why and left out of the aggregate.
int runTable(const Options& opt) {
  if (opt.replan || opt.stats) throw InputError("--table: cannot be combined with --replan or --stats");
  replay::GroupBy by;
  if (opt.by == "source") by = replay::GroupBy::kSource;
  else if (opt.by == "scene") by = replay::GroupBy::kSceneSource;
  else throw InputError(fmt::format("--by: unknown grouping '{}' (source, scene)", opt.by));
  std::vector<replay::SessionRow> rows;
  for (const std::string& path : opt.logs) {
    std::error_code ec;
    if (!std::filesystem::exists(path, ec)) throw InputError(fmt::format("log {}: no such file", path));
    try {
      rows.push_back(replay::sessionRow(replay::replayLog(path)));
    } catch (const InputError& e) {
      replay::SessionRow row;
      row.path = path;
      row.unfinished_why = fmt::format("unreadable: {}", e.what());
      rows.push_back(row);
    }
  }
  if (opt.json) fmt::print("{}\n", replay::tableJson(rows, by).dump());
  else fmt::print("{}", replay::tableText(rows, by));
  const bool any = std::any_of(rows.begin(), rows.end(), [](const replay::SessionRow& r) { return r.finished; });
  return any ? kExitOk : kExitNoSolution;
}

int run(const Options& opt) {
  requirePositive(opt.time_factor, "--time-factor");
  if (!opt.key_file.empty() && (opt.table || !opt.video.empty()))
    throw InputError("--key: not with --table or --video (they do not check tags)");
  if (opt.table) return runTable(opt);
  if (opt.logs.size() != 1)
    throw InputError(fmt::format("{} logs given: give one log, or --table for several", opt.logs.size()));
  std::unique_ptr<render3d::HeadlessGl> gl;
  if (opt.no_shadows && opt.view != "3d") throw InputError("--no-shadows: only with --video OUT --view 3d");
  if (!opt.video.empty()) {
    if (opt.replan || opt.json) throw InputError("--video: cannot be combined with --replan or --json");
    sim::checkVideoOutput(opt.video);  // before the log is read
    if (opt.view == "3d") gl = render3d::HeadlessGl::create();  // no GL context: GlUnavailable, exit 2
  }
  replay::ReplayOptions options;
  // --key, else $GRTC_KEY_FILE, else none (null: tags not checked); InputError for a bad key file.
  if (opt.video.empty()) options.key = msg::labAuth(opt.key_file).key;
  options.replan = opt.replan;
  options.replan_time_factor = opt.time_factor;
  if (!opt.json)
    options.on_replan = [](const replay::ReplanOutcome& o) {
      fmt::print("{}\n", replay::replanLine(o));
      std::fflush(stdout);
    };
  const replay::ReplayReport report = replay::replayLog(opt.logs[0], options);
  if (!opt.video.empty()) return runVideo(opt, report, std::move(gl));
  if (opt.json) {
    fmt::print("{}\n", replay::summaryJson(report).dump());
  } else {
    if (!opt.replan && !opt.stats) fmt::print("{}", replay::timelineText(report));
    if (opt.stats) fmt::print("{}\n", replay::statsTable(report));
    fmt::print("{}\n", replay::summaryLine(report));
  }
  return report.exitCode();
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{
      "grtc-replay: read a GRTC session log (LCM log file written by the coordinator or lcm-logger).\n"
      "Prints the session's timeline (scene, session states, plan requests and results, cancels,\n"
      "executions, workers appearing and disappearing, the outcome) and a summary line. Malformed or\n"
      "invalid events are counted and skipped. --stats prints a per-channel table instead of the\n"
      "timeline, --replan re-solves each successful request from its start state and seed and\n"
      "compares the plans exactly. --table LOG... prints the paper's Table I over several session logs\n"
      "(one line per session, then per source: success, proposed and successful actions, guidance time,\n"
      "session time; logs without a final session status are listed and left out).\n"
      "Exit codes: 0 log read (with --replan: every replanned request reproduced; with --table: at least\n"
      "one finished session), 1 with --replan: a plan differs or nothing could be replanned; with --table:\n"
      "no log has a final session status, 2 bad input (missing or unreadable log, bad flag; with --video also\n"
      "an unknown video extension, no ffmpeg command on PATH, an output that cannot be written, ffmpeg\n"
      "failing, or with --view 3d no GL context), 3 internal error.\n"
      "--video OUT.mp4|OUT.gif draws the session top-down as it happened (docs/distributed.md, 'Session videos'):\n"
      "executions re-simulated from the logged states at real speed (--speed K), pauses between them shortened\n"
      "to --max-pause seconds and labelled; encoded by the ffmpeg command. --view 3d draws MuJoCo's perspective\n"
      "view instead (headless GL: EGL or OSMesa, GRTC_GL), under the same caption."};
  Options opt;
  app.add_option("log", opt.logs, "the LCM log file (several with --table)")->required();
  app.add_flag("--replan", opt.replan, "re-solve every request with a successful result and compare the plans");
  app.add_flag("--stats", opt.stats,
               "per channel: messages, malformed/invalid/duplicate, bytes, mean and max size, rate (Markdown)");
  app.add_flag("--json", opt.json, "print the summary (or the table) as one JSON object on stdout instead of text");
  app.add_flag("--table", opt.table,
               "Table I over every log given: per session and per source (docs/distributed.md, 'Table I')");
  app.add_option("--by", opt.by, "with --table: group by 'source' or by 'scene' (scene and source)")
      ->capture_default_str();
  app.add_option("--time-factor", opt.time_factor,
                 "multiply each request's budget by this when replanning (a slower machine)")
      ->capture_default_str();
  app.add_option("--video", opt.video, "write the session as a video: OUT.mp4 (H.264) or OUT.gif");
  app.add_option("--speed", opt.speed, "with --video: motion this many times faster than it ran")
      ->capture_default_str();
  app.add_option("--fps", opt.fps, "with --video: frames per second, 1 to 60")->capture_default_str();
  app.add_option("--max-pause", opt.max_pause_s,
                 "with --video: the longest a pause between executions (planning, guidance) is shown, seconds")
      ->check(CLI::Range(0.0, 60.0))
      ->capture_default_str();
  app.add_option("--view", opt.view,
                 "with --video: full (robot and shelf, top-down), shelf (magnified) or 3d (MuJoCo's perspective view)")
      ->check(CLI::IsMember({"full", "shelf", "3d"}))
      ->capture_default_str();
  app.add_option("--key", opt.key_file,
                 "the lab key the session ran with (default: $GRTC_KEY_FILE): events without a tag it verifies are "
                 "counted unauthenticated and not believed (timeline, --stats, --json, --replan)");
  app.add_flag("--no-shadows", opt.no_shadows,
               "with --view 3d: no shadows (about half the CPU in software GL, BENCHMARKS.md)");
  app.add_option("--width", opt.width, "with --video: picture width in pixels")
      ->check(CLI::Range(320, 3840))
      ->capture_default_str();
  return runTool("grtc-replay", app, argc, argv, [&] { return run(opt); });
}
