// grtc-plan: plan a reach on one scene with RRT or KPIECE (no guidance).
#include <CLI/CLI.hpp>
#include <fmt/format.h>
#include <unistd.h>

#include <cstdio>
#include <nlohmann/json.hpp>

#include "grtc/common/errors.h"
#include "grtc/common/tool_main.h"
#include "grtc/planner/rtc_planner.h"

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
};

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
  const planner::PlanResult r = planner::planRtc(scene, world.snapshot(), planner::reachGoal(), config);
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
  return r.success ? kExitOk : kExitNoSolution;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{
      "grtc-plan: plan a reach to the scene's goal object with OMPL's RRT or KPIECE over MuJoCo.\n"
      "Exit codes: 0 verified plan found, 1 no plan within the time limit, 2 bad input, 3 internal error."};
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
  return runTool("grtc-plan", app, argc, argv, [&] { return run(opt); });
}
