// grtc-coordinator: runs one Guided-RTC session over the LCM bus: actions from
// the heuristic, a scripted file or the operator console; approach, push and
// reach subproblems on grtc-worker processes; execution on grtc-sim.
#include <CLI/CLI.hpp>
#include <fmt/format.h>
#include <spdlog/spdlog.h>

#include <chrono>
#include <optional>
#include <nlohmann/json.hpp>

#include "grtc/common/errors.h"
#include "grtc/common/stop_signals.h"
#include "grtc/common/tool_main.h"
#include "grtc/coordinator/coordinator.h"
#include "grtc/messaging/auth.h"
#include "grtc/messaging/bus.h"
#include "grtc/messaging/lcm_bus.h"
#include "grtc/messaging/node_loop.h"
#include "grtc/planner/actions.h"
#include "grtc/planner/session_report.h"

namespace {

using namespace grtc;

/// The margins a session executed by a robot gets unless told otherwise.
const planner::ExecutionMargins kRobotMargins{0.003, 0.008, 0.003};

struct Options {
  coordinator::CoordinatorConfig config;
  std::string executor = "sim";  ///< parsed into config.executor
  std::string planner = "kpiece";
  bool open_loop = false;
  std::string lcm_url;
  std::string key_file;
  bool json = false;
  std::string plan_out;
};

nlohmann::json toJson(const planner::SessionResult& r, const coordinator::Coordinator& c, const Options& opt) {
  nlohmann::json j = planner::sessionJson(r);
  j.update({{"session_id", c.sessionId()},
            {"log", c.logPath()},
            {"source", opt.config.source},
            {"seed", opt.config.session.seed},
            {"race", opt.config.race},
            {"executor", coordinator::executorName(opt.config.executor)},
            {"closed_loop", opt.config.session.replan_after_execution},
            {"shelf_clearance_m", opt.config.session.margins.shelf_clearance_m},
            {"grasp_depth_margin_m", opt.config.session.margins.grasp_depth_margin_m},
            {"grasp_lateral_margin_m", opt.config.session.margins.grasp_lateral_margin_m}});
  const coordinator::Coordinator::Resends n = c.resends();
  j["resends"] = {{"plan_requests", n.plan_requests},
                  {"exec_requests", n.exec_requests},
                  {"cancels", n.cancels},
                  {"total", n.total()}};
  return j;
}

int run(Options& opt) {
  const auto kind = planner::parsePlannerKind(opt.planner);
  if (!kind) throw InputError(fmt::format("--planner: unknown planner '{}' (rrt, kpiece)", opt.planner));
  opt.config.session.planner = *kind;
  opt.config.executor = coordinator::parseExecutorKind(opt.executor);
  opt.config.session.replan_after_execution = opt.config.executor == coordinator::ExecutorKind::kBridge && !opt.open_loop;
  msg::logToStderr("coordinator");
  auto lcm = msg::connect(msg::resolveUrl(opt.lcm_url));
  msg::Bus bus(lcm, msg::instanceId("coordinator"), systemClock(), msg::labAuth(opt.key_file));
  coordinator::Coordinator coord(bus, opt.config);
  installStopSignals();
  // Lingers so that the final status and the last messages reach the log.
  msg::runNode(bus, coord, stopFlag(), {.linger = std::chrono::milliseconds(500)});
  spdlog::info("bus: {}", bus.countsSummary());
  const planner::SessionResult r = coord.result();
  if (!opt.plan_out.empty())
    planner::writeExecutedPlan(opt.plan_out, coord.scene(), coord.startState(), r, "lcm:" + opt.config.source,
                               opt.config.session.seed);
  if (opt.json) {
    fmt::print("{}\n", toJson(r, coord, opt).dump());
  } else {
    fmt::print("{}; session {}, log {}\n", planner::sessionText(r), coord.sessionId(), coord.logPath());
  }
  return coord.exitCode();
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{
      "grtc-coordinator: one Guided-RTC session over LCM (docs/distributed.md). Needs grtc-sim and at least one\n"
      "grtc-worker on the same bus.\n"
      "Exit codes: 0 goal reached with a verified, executed plan, 1 not reached, 2 bad input, 3 internal error,\n"
      "4 no state server or workers answered within --wait."};
  Options opt;
  auto& c = opt.config;
  app.add_option("--source", c.source, "heuristic, heuristic-paper, scripted:FILE, console, or none (reach at once: the RRT/KPIECE baseline)")->capture_default_str();
  app.add_option("--planner", opt.planner, "rrt or kpiece")->capture_default_str();
  app.add_option("--executor", opt.executor,
                 "sim: grtc-sim executes; bridge: grtc-bridge executes on a robot, every action planned from the observed state")
      ->capture_default_str();
  app.add_flag("--open-loop", opt.open_loop,
               "with a bridge: a reach that fails in execution ends the session (default: re-plan from the observed state)");
  // Margins: the paper's rules (0) with --executor sim, kRobotMargins with a
  // robot (BENCHMARKS.md, Table II: they turn most missed grasps into successes).
  std::optional<double> shelf_clearance, grasp_margin, grasp_lateral_margin;
  app.add_option("--shelf-clearance", shelf_clearance,
                 fmt::format("plans keep the robot this far from the walls, m (default 0; {} with --executor bridge)",
                             kRobotMargins.shelf_clearance_m));
  app.add_option("--grasp-margin", grasp_margin,
                 fmt::format("straight reaches end with the goal this far inside palm face and fingertips where the "
                             "shelf allows it, m (default 0; {} with --executor bridge)",
                             kRobotMargins.grasp_depth_margin_m));
  app.add_option("--grasp-lateral-margin", grasp_lateral_margin,
                 fmt::format("... and this much nearer the middle of the finger gap, m (default 0; {} with --executor "
                             "bridge)",
                             kRobotMargins.grasp_lateral_margin_m));
  app.add_option("--time-limit", c.session.overall_time_s, "T_overall, seconds")->capture_default_str();
  app.add_option("--push-time-limit", c.session.pushing_time_s, "T_pushing, seconds")->capture_default_str();
  app.add_option("--seed", c.session.seed, "session seed (each subproblem derives its own)")->capture_default_str();
  app.add_option("--reach-probe", c.reach_probe_s,
                 "reach probes between actions: first budget, s (0: none; default 3 for the heuristic and "
                 "scripted sources, none for console and none)");
  bool interleave = false;
  app.add_flag("--interleave-reach", interleave,
               "reach probes between the actions even with two workers or more (default: a worker of its own "
               "plans the reach beside the actions)");
  app.add_option("--race", c.race, "workers raced on each subproblem, with different seeds")->capture_default_str();
  app.add_option("--min-workers", c.min_workers, "wait for this many workers before starting")->capture_default_str();
  app.add_option("--worker-timeout", c.worker_timeout_s, "seconds without a heartbeat before a worker's request moves")
      ->capture_default_str();
  app.add_option("--wait", c.system_wait_s, "seconds to wait for the state server and workers")->capture_default_str();
  app.add_option("--session-id", c.session_id, "default: s<UTC time>-<pid>");
  app.add_option("--log-dir", c.log_dir, "session logs (default $GRTC_LOG_DIR or ~/.local/state/grtc/sessions)");
  app.add_option("--lcm-url", opt.lcm_url, "default $LCM_DEFAULT_URL or " + std::string(msg::kProjectUrl));
  app.add_option("--key", opt.key_file, msg::kKeyOptionHelp);
  app.add_flag("--json", opt.json, "one JSON object with the outcome on stdout");
  app.add_option("--plan-out", opt.plan_out, "write the executed plan here (docs/plan_format.md)");
  bool no_direct = false;
  app.add_flag("--no-direct", no_direct, "sample only: do not try straight paths first (benchmarks)");
  std::vector<std::string> sample_only;
  app.add_option("--sample-only", sample_only, "phases that skip straight paths: approach, push, reach (benchmarks)")
      ->delimiter(',');
  app.callback([&] {
    const planner::ExecutionMargins defaults = opt.executor == "bridge" ? kRobotMargins : planner::ExecutionMargins{};
    c.session.margins = {shelf_clearance.value_or(defaults.shelf_clearance_m),
                         grasp_margin.value_or(defaults.grasp_depth_margin_m),
                         grasp_lateral_margin.value_or(defaults.grasp_lateral_margin_m)};
    c.session.try_direct = !no_direct;
    c.reach_beside = !interleave;
    for (const std::string& phase : sample_only) {
      const auto kind = planner::parseSubproblemKind(phase);
      if (!kind) throw CLI::ValidationError("--sample-only", "unknown phase '" + phase + "' (approach, push, reach)");
      c.session.sample_only.insert(*kind);
    }
  });
  return runTool("grtc-coordinator", app, argc, argv, [&] { return run(opt); });
}
