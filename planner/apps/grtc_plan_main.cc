// grtc-plan: plan a reach on one scene with RRT or KPIECE (no guidance).
#include <CLI/CLI.hpp>
#include <fmt/format.h>
#include <unistd.h>

#include <cstdio>
#include <nlohmann/json.hpp>

#include "grtc/common/errors.h"
#include "grtc/common/tool_main.h"
#include "grtc/planner/rtc_planner.h"
#include "grtc/sim/video.h"

namespace {

using namespace grtc;

struct Options {
  std::string scene;
  std::string planner = "kpiece";
  std::string time_limit = "60";
  unsigned seed = 1;
  bool json = false;
  std::string plan_out;
  double control_duration_s = 1.0;
  double max_linear = 0.05;
  double max_angular = 0.05;
  double goal_bias = 0.1;
  std::string video;
  double speed = 1.0, fps = 10.0;
};

// --video: the start, the planning time (at most 2 s of it), the verified
// plan re-simulated at --speed, the end.
void writePlanVideo(const Options& opt, const std::shared_ptr<const sim::Scene>& scene, const sim::Snapshot& start,
                    const planner::PlanResult& r) {
  sim::Timeline tl;
  tl.first = start;
  tl.start_label = fmt::format("start: scene {}", scene->label());
  const std::string detail = fmt::format("reach with {}, seed {}", opt.planner, opt.seed);
  tl.marks.push_back({0.0, fmt::format("planning the reach"), detail, 0, std::nullopt});
  tl.executions.push_back({r.planning_time_s, r.planning_time_s + r.plan.totalDuration(), start, r.plan,
                           fmt::format("executing the reach ({} controls)", r.plan.controls.size()), r.resim.final_state});
  tl.end_s = r.planning_time_s + r.plan.totalDuration();
  tl.end_label = r.resim.goal_reached ? "goal in the gripper" : "goal not reached";
  sim::VideoOptions vo;
  vo.fps = opt.fps;
  vo.speed = opt.speed;
  vo.progress = sim::videoProgressLine(opt.video, isatty(fileno(stderr)));
  const sim::VideoStats s = sim::writeVideo(scene, sim::layoutTimeline(tl, 2.0, 1.5), opt.video, vo);
  if (!opt.json) fmt::print("video {}: {} frames, {:.1f} s, made in {:.1f} s\n", opt.video, s.frames, s.duration_s, s.wall_s);
}

// Parsed by hand so that "abc" and "-3" both get our one-line message.
double parseTimeLimit(const std::string& text) {
  size_t used = 0;
  double v = 0;
  try {
    v = std::stod(text, &used);
  } catch (const std::exception&) {
    used = 0;
  }
  if (used != text.size() || !(v > 0) || !std::isfinite(v))
    throw InputError(fmt::format("--time-limit: '{}' is not a positive number of seconds", text));
  return v;
}

int run(const Options& opt) {
  const auto planner = planner::parsePlannerKind(opt.planner);
  if (!planner) throw InputError(fmt::format("--planner: unknown planner '{}' (rrt, kpiece)", opt.planner));
  planner::RtcConfig config;
  config.planner = *planner;
  config.time_limit_s = parseTimeLimit(opt.time_limit);
  config.seed = opt.seed;
  config.control_duration_s = opt.control_duration_s;
  config.bounds = {opt.max_linear, opt.max_angular};
  config.goal_bias = opt.goal_bias;
  planner::validate(config);
  if (!opt.video.empty()) sim::checkVideoOutput(opt.video);  // before planning
  auto scene = sim::Scene::loadFile(opt.scene);

  const bool tty = isatty(fileno(stderr));
  config.on_progress = [&](const planner::PlanningProgress& p) {
    const std::string line = fmt::format(
        "planning reach with {}: {:5.1f} s / {:.0f} s, tree {} motions, {} propagations ({:.0f}/s)",
        opt.planner, p.elapsed_s, p.budget_s, p.tree_motions + 1, p.propagations,
        p.elapsed_s > 0 ? p.propagations / p.elapsed_s : 0.0);
    if (tty) fmt::print(stderr, "\r{}\x1b[K", line);
    else if (!opt.json) fmt::print(stderr, "{}\n", line);
  };
  sim::World world(scene);
  const sim::Snapshot start = world.snapshot();
  const planner::PlanResult r = planner::planRtc(scene, start, planner::reachGoal(), config);
  if (tty) fmt::print(stderr, "\n");

  if (!opt.plan_out.empty() && r.success) {
    std::vector<std::string> names;
    for (const auto& o : scene->objects()) names.push_back(o.name);
    planner::writePlanFile(opt.plan_out,
                           {opt.scene, opt.planner, opt.seed, r.planning_time_s, scene->model()->opt.timestep},
                           r.plan, r.resim.states, names);
  }
  if (opt.json) {
    nlohmann::json j = {{"success", r.success},
                        {"planning_time_s", r.planning_time_s},
                        {"planner", opt.planner},
                        {"seed", opt.seed},
                        {"scene", opt.scene},
                        {"time_limit_s", config.time_limit_s},
                        {"num_controls", r.plan.controls.size()},
                        {"path_duration_s", r.plan.totalDuration()},
                        {"exact", r.exact},
                        {"verified", r.verified},
                        {"failure_reason", r.failure_reason.empty() ? nullptr : nlohmann::json(r.failure_reason)},
                        {"propagations", r.stats.propagations},
                        {"tree_vertices", r.stats.tree_vertices},
                        {"closest_goal_distance_m", r.stats.closest_goal_distance}};
    fmt::print("{}\n", j.dump());
  } else if (r.success) {
    fmt::print("success: {} found a verified plan in {:.2f} s: {} controls, {:.1f} s of motion{}\n",
               opt.planner, r.planning_time_s, r.plan.controls.size(), r.plan.totalDuration(),
               opt.plan_out.empty() ? "" : ", written to " + opt.plan_out);
  } else {
    fmt::print("no plan: {} after {:.2f} s ({}; {} propagations, tree {} vertices, closest {:.3f} m)\n",
               opt.planner, r.planning_time_s, r.failure_reason, r.stats.propagations,
               r.stats.tree_vertices, r.stats.closest_goal_distance);
  }
  // Last: a video that cannot be made loses neither the plan file nor the result line.
  std::fflush(stdout);
  if (!opt.video.empty()) {
    if (r.success) writePlanVideo(opt, scene, start, r);
    else fmt::print(stderr, "grtc-plan: no plan, no video written to {}\n", opt.video);
  }
  return r.success ? kExitOk : kExitNoSolution;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{
      "grtc-plan: plan a reach to the scene's goal object with OMPL's RRT or KPIECE over MuJoCo.\n"
      "Exit codes: 0 verified plan found, 1 no plan within the time limit, 2 bad input (with --video also an\n"
      "unknown video extension, no ffmpeg on PATH, an output that cannot be written, ffmpeg failing), 3 internal error."};
  Options opt;
  app.add_option("--scene", opt.scene, "scene MJCF file (docs/scenes.md)")->required();
  app.add_option("--planner", opt.planner, "rrt or kpiece")->capture_default_str();
  app.add_option("--time-limit", opt.time_limit, "planning budget, wall-clock seconds")->capture_default_str();
  app.add_option("--seed", opt.seed, "random seed (same seed and scene, same plan)")->capture_default_str();
  app.add_flag("--json", opt.json, "print one JSON object with the outcome on stdout");
  app.add_option("--plan-out", opt.plan_out, "write the verified plan here (docs/plan_format.md)");
  app.add_option("--control-duration", opt.control_duration_s, "seconds each twist is held")->capture_default_str();
  app.add_option("--max-linear", opt.max_linear, "twist bound |vx|, |vy| in m/s")->capture_default_str();
  app.add_option("--max-angular", opt.max_angular, "twist bound |wz| in rad/s")->capture_default_str();
  app.add_option("--goal-bias", opt.goal_bias, "planner goal bias in [0, 1]")->capture_default_str();
  app.add_option("--video", opt.video, "write the verified plan as a video: OUT.mp4 or OUT.gif (ffmpeg)");
  app.add_option("--speed", opt.speed, "with --video: motion this many times faster than planned")->capture_default_str();
  app.add_option("--fps", opt.fps, "with --video: frames per second, 1 to 60")->capture_default_str();
  return runTool("grtc-plan", app, argc, argv, [&] { return run(opt); });
}
