// `grtc-bench propagation`: planner throughput against a bare mj_step loop.
#include <fmt/format.h>

#include <nlohmann/json.hpp>

#include "commands.h"
#include "grtc/common/errors.h"
#include "propagation_bench.h"

namespace grtc::bench {

void addPropagationCommand(CLI::App& app) {
  struct Options {
    std::string scene = std::string(GRTC_SOURCE_DIR) + "/scenes/bench/scene_01.xml";
    double budget_s = 20.0;
    unsigned seed = 1;
    bool json = false;
  };
  auto opt = std::make_shared<Options>();
  CLI::App* cmd = app.add_subcommand(
      "propagation", "planner propagation throughput vs a raw mj_step loop over the same propagations");
  cmd->add_option("--scene", opt->scene, "scene file")->capture_default_str();
  cmd->add_option("--budget", opt->budget_s, "planning seconds per planner")->capture_default_str();
  cmd->add_option("--seed", opt->seed, "planner seed")->capture_default_str();
  cmd->add_flag("--json", opt->json, "one JSON object per planner on stdout");
  cmd->callback([opt] {
    if (!(opt->budget_s > 0)) throw InputError(fmt::format("--budget must be positive, got {}", opt->budget_s));
    if (!opt->json)
      fmt::print("{:<8} {:>12} {:>12} {:>14} {:>14} {:>8}\n", "planner", "propagations", "steps",
                 "planner st/s", "raw st/s", "kept");
    for (auto kind : {planner::PlannerKind::kRrt, planner::PlannerKind::kKpiece}) {
      const PropagationFigures f = measurePropagation(opt->scene, kind, opt->budget_s, opt->seed);
      if (opt->json) {
        fmt::print("{}\n", nlohmann::json{{"planner", f.planner},
                                          {"scene", opt->scene},
                                          {"propagations", f.propagations},
                                          {"physics_steps", f.physics_steps},
                                          {"planner_cpu_s", f.planner_cpu_s},
                                          {"raw_cpu_s", f.raw_cpu_s},
                                          {"planner_steps_per_s", f.planner_steps_per_s()},
                                          {"raw_steps_per_s", f.raw_steps_per_s()},
                                          {"kept_fraction", f.kept_fraction()}}
                                .dump());
      } else {
        fmt::print("{:<8} {:>12} {:>12} {:>14.0f} {:>14.0f} {:>7.1f}%\n", f.planner, f.propagations,
                   f.physics_steps, f.planner_steps_per_s(), f.raw_steps_per_s(),
                   100.0 * f.kept_fraction());
      }
    }
  });
}

}  // namespace grtc::bench
