// grtc-bridge: executes the current session's plans on a robot backend,
// safely, and reports the observed world after each (docs/bridge.md).
#include <CLI/CLI.hpp>
#include <fmt/format.h>
#include <spdlog/spdlog.h>

#include <algorithm>
#include <cstdio>
#include <sstream>

#include "grtc/bridge/bridge.h"
#include "grtc/common/errors.h"
#include "grtc/common/stop_signals.h"
#include "grtc/common/tool_main.h"
#include "grtc/messaging/auth.h"
#include "grtc/messaging/bus.h"
#include "grtc/messaging/lcm_bus.h"
#include "grtc/messaging/node_loop.h"

namespace {

using namespace grtc;

struct Options {
  std::string backend = "sim";
  std::string perturbation = "none";
  unsigned seed = 1;
  bool open_loop = false;
  std::string workspace;
  std::string lcm_url;
  std::string key_file;
  std::string id;
  bridge::BridgeConfig config;
  bridge::LcmBackendConfig lcm;
};

bridge::Workspace parseWorkspace(const std::string& text) {
  std::vector<double> v;
  std::stringstream in(text);
  std::string item;
  while (std::getline(in, item, ',')) {
    try {
      size_t used = 0;
      v.push_back(std::stod(item, &used));
      if (used != item.size()) throw std::invalid_argument(item);
    } catch (const std::exception&) {
      throw InputError(fmt::format("--workspace: '{}' is not a number (expected x_min,x_max,y_min,y_max in metres)", item));
    }
  }
  if (v.size() != 4) throw InputError(fmt::format("--workspace: {} numbers, expected 4 (x_min,x_max,y_min,y_max)", v.size()));
  return {v[0], v[1], v[2], v[3]};
}

int run(Options& opt) {
  if (opt.open_loop) opt.config.deviation_limit_m = 0;
  if (!opt.workspace.empty()) opt.config.limits.workspace = parseWorkspace(opt.workspace);
  bridge::validate(opt.config);
  const std::string url = msg::resolveUrl(opt.lcm_url);
  const std::string id = opt.id.empty() ? msg::instanceId("bridge") : opt.id;
  auto lcm = msg::connect(url);
  msg::Bus bus(lcm, id, systemClock(), msg::labAuth(opt.key_file));

  std::unique_ptr<bridge::RobotBackend> backend;
  std::string described;
  const auto presets = bridge::perturbationPresetNames();
  if (std::find(presets.begin(), presets.end(), opt.perturbation) == presets.end())
    throw InputError(fmt::format("--perturbation: unknown preset '{}' (none, mild, strong)", opt.perturbation));
  if (opt.backend == "sim") {
    bridge::Perturbation p = bridge::perturbationPreset(opt.perturbation);
    p.seed = opt.seed;
    backend = bridge::makeSimBackend(p);
    described = fmt::format("sim backend, perturbation '{}' seed {}", opt.perturbation, opt.seed);
  } else if (opt.backend == "lcm") {
    backend = bridge::makeLcmBackend(bus, opt.lcm);
    described = fmt::format("lcm backend: twists on {}, poses from {}", opt.lcm.twist_channel, opt.lcm.mocap_channel);
  } else {
    throw InputError(fmt::format("--backend: '{}' is neither 'sim' nor 'lcm'", opt.backend));
  }
  bridge::Bridge b(bus, std::move(backend), opt.config);
  installStopSignals();
  spdlog::info("{}: {} on {}; {}; limits {:.2f} m/s, {:.2f} rad/s, {:.1f} m/s^2; watchdog {:.1f} s", id, described, url,
               opt.config.deviation_limit_m > 0 ? fmt::format("closed loop, deviation limit {:.3f} m", opt.config.deviation_limit_m)
                                                : std::string("open loop"),
               opt.config.limits.max_linear_mps, opt.config.limits.max_angular_rps, opt.config.limits.max_linear_accel,
               opt.config.watchdog_s);
  msg::runNode(bus, b, stopFlag());  // on a signal the robot is braked first
  const auto s = b.stats();
  fmt::print(stderr, "grtc-bridge: stopped: {} executed ({} stopped early), {} refused, {} observations adopted, largest deviation {:.3f} m; {}\n",
             s.executed, s.stopped, s.refused, s.observations, s.max_deviation_m, bus.countsSummary());
  return kExitOk;
}

}  // namespace

int main(int argc, char** argv) {
  msg::logToStderr("grtc-bridge");
  CLI::App app{
      "grtc-bridge: executes the current session's verified plans (GRTC_EXEC_REQUEST) on a robot backend within its own\n"
      "limits, stops on e-stop (GRTC_ESTOP), watchdog and deviation, and publishes the observed state after each\n"
      "execution (GRTC_OBSERVED_STATE; run grtc-sim with --executor bridge). docs/bridge.md.\n"
      "Exit codes: 0 stopped by a signal, 2 bad input, 3 internal error."};
  Options opt;
  auto& c = opt.config;
  app.add_option("--backend", opt.backend, "sim (a perturbed simulated world) or lcm (a robot driver + motion capture)")
      ->capture_default_str();
  app.add_option("--perturbation", opt.perturbation, "sim backend: none, mild or strong (docs/real_world.md)")
      ->capture_default_str();
  app.add_option("--seed", opt.seed, "sim backend: seed of the perturbation's draws")->capture_default_str();
  app.add_option("--deviation-limit", c.deviation_limit_m,
                 "closed loop: stop when the observed state is this far (m) from the plan's expected state")
      ->capture_default_str();
  app.add_flag("--open-loop", opt.open_loop, "never stop for deviation (the paper's open-loop execution)");
  app.add_option("--max-linear", c.limits.max_linear_mps, "twist limit |(vx, vy)|, m/s")->capture_default_str();
  app.add_option("--max-angular", c.limits.max_angular_rps, "twist limit |wz|, rad/s")->capture_default_str();
  app.add_option("--max-linear-accel", c.limits.max_linear_accel, "m/s^2")->capture_default_str();
  app.add_option("--max-angular-accel", c.limits.max_angular_accel, "rad/s^2")->capture_default_str();
  app.add_option("--max-request-age", c.limits.max_request_age_s, "older requests are stale, s")->capture_default_str();
  app.add_option("--workspace", opt.workspace,
                 "x_min,x_max,y_min,y_max of the base origin, m (default: the start and the shelf, 0.5 m margin)");
  app.add_option("--watchdog", c.watchdog_s, "stop when the coordinator is silent this long while executing, s")
      ->capture_default_str();
  app.add_option("--tick", c.tick_s, "command period, s")->capture_default_str();
  app.add_option("--settle", c.settle_s, "held still this long after a plan before observing, s")->capture_default_str();
  app.add_option("--pace", c.pace, "sim backend: 0 as fast as possible, 1 real time")->capture_default_str();
  app.add_option("--session", c.session_id, "take plans from this session only (default: the running one)");
  app.add_option("--twist-channel", opt.lcm.twist_channel, "lcm backend: robot_twist_t out")->capture_default_str();
  app.add_option("--mocap-channel", opt.lcm.mocap_channel, "lcm backend: mocap_t in")->capture_default_str();
  app.add_option("--mocap-timeout", opt.lcm.mocap_timeout_s, "lcm backend: an older mocap frame is lost, s")
      ->capture_default_str();
  app.add_option("--lcm-url", opt.lcm_url, "default $LCM_DEFAULT_URL or " + std::string(msg::kProjectUrl));
  app.add_option("--key", opt.key_file, msg::kKeyOptionHelp);
  app.add_option("--id", opt.id, "sender id on the bus (default bridge-<host>-<pid>)");
  return runTool("grtc-bridge", app, argc, argv, [&] { return run(opt); });
}
