// grtc-guide: one Guided-RTC session (paper, Algorithm 1) on a scene, with
// actions from a file or from the straight-line heuristic.
#include <CLI/CLI.hpp>
#include <fmt/format.h>
#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <fstream>
#include <nlohmann/json.hpp>

#include "grtc/common/errors.h"
#include "grtc/common/tool_main.h"
#include "grtc/planner/action_source_factory.h"
#include "grtc/planner/background_reach.h"
#include "grtc/planner/guided_session.h"
#include "grtc/planner/scripted_source.h"
#include "grtc/planner/session_report.h"
#include "grtc/planner/tuning_options.h"
#include "grtc/sim/video.h"

namespace {

using namespace grtc;

struct Options {
  std::string scene;
  std::string source = "heuristic";
  std::string planner = "kpiece";
  double time_limit_s = 300.0;
  double push_time_limit_s = 10.0;
  unsigned seed = 1;
  double reach_probe_s = planner::GuidedConfig{}.reach_probe_s;
  bool short_blocked_probes = planner::GuidedConfig{}.short_blocked_probes;
  double blocked_probe_sampling_s = planner::GuidedConfig{}.blocked_probe_sampling_s;
  std::string with;  // KEY=VALUE+...: session and heuristic options by name
  bool background_reach = false;
  bool json = false;
  std::string plan_out;
  std::string actions_out;
  std::string video;
  double speed = 1.0, fps = 10.0;
};

// For --video: the session's phases and executions on its clock, executed
// as the in-process session does (the world becomes the prediction).
class VideoRecorder : public planner::PlanExecutor {
 public:
  explicit VideoRecorder(double target_radius_m) : radius_(target_radius_m) {}
  planner::ExecutionOutcome execute(const sim::Snapshot& start, const Plan& plan, const sim::Snapshot& predicted,
                                    const std::string& label) override {
    const double t = now();
    timeline.executions.push_back({t, t, start, plan, "executing " + label, predicted});
    return {true, "", predicted};
  }
  void onProgress(const planner::SessionProgress& p) {
    const std::string phase = p.phase == "guidance" ? "waiting for guidance"
                              : p.phase == "executing" ? "executing"
                                                       : "planning the " + p.phase;
    if (!timeline.marks.empty() && timeline.marks.back().phase == phase && timeline.marks.back().action == p.action_index)
      return;
    timeline.marks.push_back({now(), phase, "", p.action_index, {}});
  }
  /// The actions, their targets and outcomes, known once the session is over
  /// (SessionResult::actions, one per proposal; the final reach is not there).
  void finish(const planner::SessionResult& r, const sim::Snapshot& start) {
    for (sim::TimelineMark& m : timeline.marks) {
      const auto i = static_cast<size_t>(m.action);
      if (m.action >= 0 && i < r.actions.size()) {
        const planner::HighLevelAction& a = r.actions[i].outcome.action;
        m.detail = fmt::format("action {}: {}", i, planner::describe(a));
        if (!a.isReach() && m.phase != "planning the reach") m.target = sim::TargetDisc{a.x, a.y, radius_};
      } else if (m.action >= 0) {
        m.detail = fmt::format("action {}: reach the goal", m.action);
      }
      if (m.action > 0 && static_cast<size_t>(m.action) <= r.actions.size()) {
        const planner::ActionOutcome& o = r.actions[i - 1].outcome;
        m.detail += fmt::format("  |  last: action {} {}", i - 1,
                                o.success ? "done" : fmt::format("failed in {}: {}", o.failed_phase, o.reason));
      }
    }
    timeline.first = start;
    timeline.end_s = now();
    timeline.last = r.final_state;
    timeline.end_label = r.success ? "goal in the gripper" : "not reached: " + r.failure_reason;
  }
  sim::Timeline timeline;

 private:
  double now() const { return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0_).count(); }
  std::chrono::steady_clock::time_point t0_ = std::chrono::steady_clock::now();
  double radius_;
};

nlohmann::json toJson(const planner::SessionResult& r, const Options& opt) {
  nlohmann::json j = planner::sessionJson(r);
  j.update({{"scene", opt.scene},
            {"source", opt.source},
            {"planner", opt.planner},
            {"seed", opt.seed},
            {"background_reach", opt.background_reach},
            {"time_limit_s", opt.time_limit_s},
            {"push_time_limit_s", opt.push_time_limit_s}});
  return j;
}

int run(const Options& opt) {
  const auto kind = planner::parsePlannerKind(opt.planner);
  if (!kind) throw InputError(fmt::format("--planner: unknown planner '{}' (rrt, kpiece)", opt.planner));
  planner::GuidedConfig config;
  config.planner = *kind;
  config.overall_time_s = opt.time_limit_s;
  config.pushing_time_s = opt.push_time_limit_s;
  config.seed = opt.seed;
  config.reach_probe_s = opt.reach_probe_s;
  config.short_blocked_probes = opt.short_blocked_probes;
  config.blocked_probe_sampling_s = opt.blocked_probe_sampling_s;
  planner::HeuristicConfig heuristic;
  if (!opt.with.empty()) planner::applyTuningOptions(opt.with, heuristic, config, "--with");
  if (!opt.video.empty()) sim::checkVideoOutput(opt.video);  // before the session
  auto scene = sim::Scene::loadFile(opt.scene);
  auto source = planner::makeActionSource(opt.source, opt.seed, heuristic);
  VideoRecorder recorder(config.target_diameter_m / 2);

  const bool tty = isatty(fileno(stderr));
  std::string last_phase;
  auto progress = [&](const planner::SessionProgress& p) {
    const std::string line = fmt::format("[{:5.1f} / {:.0f} s] action {}: {} {}{}", p.session_elapsed_s,
                                         p.session_budget_s, p.action_index + 1, p.phase, p.action,
                                         p.phase_budget_s > 0 ? fmt::format(" ({:.1f} / {:.1f} s)", p.phase_elapsed_s,
                                                                            p.phase_budget_s)
                                                              : "");
    if (tty) fmt::print(stderr, "\r{}\x1b[K", line);
    else if (!opt.json && p.phase != last_phase) fmt::print(stderr, "{}\n", line);
    last_phase = p.phase;
    if (!opt.video.empty()) recorder.onProgress(p);
  };
  sim::World world(scene);
  const sim::Snapshot start = world.snapshot();
  // A spare core plans the reach beside the actions (not reproducible to
  // the bit: which of two threads finds a plan first depends on timing).
  planner::LocalSolver background_solver(scene);
  planner::ThreadedBackgroundReach background(background_solver);
  planner::SessionBackends backends;
  if (opt.background_reach) backends.background_reach = &background;
  if (!opt.video.empty()) backends.executor = &recorder;
  const planner::SessionResult r = planner::runGuidedSession(scene, start, *source, config, progress, backends);
  if (tty) fmt::print(stderr, "\n");

  if (!opt.plan_out.empty()) planner::writeExecutedPlan(opt.plan_out, scene, start, r, "guided:" + opt.source, opt.seed);
  if (!opt.actions_out.empty()) {
    // The pushes that worked, then the reach: guidance to replay with
    // --source scripted:FILE or grtc-bench's grtc-scripted approach.
    std::vector<planner::HighLevelAction> replay;
    for (const planner::ActionRecord& a : r.actions)
      if (a.outcome.success) replay.push_back(a.outcome.action);
    if (r.reached_reach_action) replay.push_back(planner::HighLevelAction::reach());
    std::ofstream out(opt.actions_out);
    out << "# recorded by grtc-guide --source " << opt.source << " --seed " << opt.seed << " on " << opt.scene
        << (r.success ? " (reached)" : " (not reached)") << "\n"
        << planner::formatActions(replay);
    if (!out) throw InputError(fmt::format("--actions-out {}: cannot write", opt.actions_out));
  }
  if (opt.json) {
    fmt::print("{}\n", toJson(r, opt).dump());
  } else {
    fmt::print("{}{}\n", planner::sessionText(r),
               opt.plan_out.empty() || r.executed.controls.empty() ? "" : ", executed plan written to " + opt.plan_out);
  }
  // Last: a video that cannot be made loses neither the files nor the result line.
  std::fflush(stdout);
  if (!opt.video.empty()) {
    recorder.finish(r, start);
    recorder.timeline.start_label = fmt::format("start: scene {}, source {}", scene->label(), opt.source);
    sim::VideoOptions vo;
    vo.fps = opt.fps;
    vo.speed = opt.speed;
    vo.progress = sim::videoProgressLine(opt.video, tty);
    const sim::VideoStats s = sim::writeVideo(scene, sim::layoutTimeline(recorder.timeline, 2.0, 1.5), opt.video, vo);
    if (!opt.json)
      fmt::print("video {}: {} frames, {:.1f} s, made in {:.1f} s\n", opt.video, s.frames, s.duration_s, s.wall_s);
  }
  return r.success ? kExitOk : kExitNoSolution;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{
      "grtc-guide: a Guided-RTC session: high-level actions (from a file or the straight-line heuristic)\n"
      "become approach, push and reach planning problems.\n"
      "Exit codes: 0 goal reached with a verified plan, 1 not reached, 2 bad input (with --video also an unknown\n"
      "video extension, no ffmpeg on PATH, an output that cannot be written, ffmpeg failing), 3 internal error."};
  Options opt;
  app.add_option("--scene", opt.scene, "scene MJCF file (docs/scenes.md)")->required();
  app.add_option("--source", opt.source, "scripted:FILE, heuristic or heuristic-paper")->capture_default_str();
  app.add_option("--planner", opt.planner, "rrt or kpiece")->capture_default_str();
  app.add_option("--time-limit", opt.time_limit_s, "T_overall, seconds")->capture_default_str();
  app.add_option("--push-time-limit", opt.push_time_limit_s, "T_pushing, seconds")->capture_default_str();
  app.add_option("--seed", opt.seed, "session seed")->capture_default_str();
  app.add_option("--reach-probe", opt.reach_probe_s,
                 "reach probes between actions: first budget, seconds (doubles on an unchanged state; 0: none)")
      ->capture_default_str();
  app.add_option("--short-blocked-probes", opt.short_blocked_probes,
                 "probes follow the proposal: none before a proposed reach, and before a proposed push on a new "
                 "state only the straight paths and --blocked-probe-sampling seconds of sampling")
      ->capture_default_str();
  app.add_option("--blocked-probe-sampling", opt.blocked_probe_sampling_s,
                 "sampling after the straight paths of a short probe, seconds")
      ->capture_default_str();
  app.add_option("--with", opt.with,
                 "session and heuristic options by name, KEY=VALUE+KEY=VALUE (the keys of grtc-bench's "
                 "grtc-heuristic-with, docs/experiments.md), applied after the flags above");
  app.add_flag("--background-reach", opt.background_reach,
               "plan the reach on a thread of its own beside the actions instead of probes between them "
               "(for a spare core; timing decides which plan wins, so runs are not bit-reproducible)");
  app.add_flag("--json", opt.json, "one JSON object with the outcome on stdout");
  app.add_option("--plan-out", opt.plan_out, "write the executed plan here (docs/plan_format.md)");
  app.add_option("--actions-out", opt.actions_out,
                 "write the successful actions and the reach as an action file (replayable guidance)");
  app.add_option("--video", opt.video,
                 "write the session as a video: OUT.mp4 or OUT.gif (ffmpeg): executions re-simulated, pauses shortened");
  app.add_option("--speed", opt.speed, "with --video: motion this many times faster than planned")->capture_default_str();
  app.add_option("--fps", opt.fps, "with --video: frames per second, 1 to 60")->capture_default_str();
  return runTool("grtc-guide", app, argc, argv, [&] { return run(opt); });
}
