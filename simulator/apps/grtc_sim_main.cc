// grtc-sim: the state server. Serves one scene and its authoritative world
// state over LCM and executes verified plans (docs/sim_server.md).
#include <CLI/CLI.hpp>
#include <fmt/format.h>
#include <spdlog/sinks/stdout_color_sinks.h>
#include <spdlog/spdlog.h>

#include <cstdio>

#include "grtc/common/errors.h"
#include "grtc/common/stop_signals.h"
#include "grtc/common/tool_main.h"
#include "grtc/messaging/auth.h"
#include "grtc/messaging/bus.h"
#include "grtc/messaging/lcm_bus.h"
#include "grtc/messaging/node_loop.h"
#include "grtc/sim_server/sim_server.h"

namespace {

using namespace grtc;

struct Options {
  std::string scene;
  std::string lcm_url;
  std::string key_file;
  std::string id;
  sim_server::SimServerConfig config;
};

int run(Options& opt) {
  sim_server::validate(opt.config);
  sim_server::ServedScene scene = sim_server::serveSceneFile(opt.scene);
  const std::string url = msg::resolveUrl(opt.lcm_url);
  const std::string id = opt.id.empty() ? msg::instanceId("sim") : opt.id;
  auto lcm = msg::connect(url);
  msg::Bus bus(lcm, id, systemClock(), msg::labAuth(opt.key_file));
  const std::string scene_id = scene.scene_id;
  sim_server::SimServer server(bus, std::move(scene), opt.config);

  installStopSignals();
  spdlog::info("{}: serving scene {} (id {}) at state {}{} on {}; pace {}", id, opt.scene, scene_id,
               server.stateId(), server.resumed() ? " (resumed)" : "", url,
               opt.config.pace > 0 ? fmt::format("{}x real time", opt.config.pace) : std::string("as fast as possible"));
  msg::runNode(bus, server, stopFlag());

  const auto s = server.stats();
  fmt::print(stderr, "grtc-sim: stopped at state {}: {} executed ({} failed), {} refused, {} repeated; {}\n",
             server.stateId(), s.executed, s.failed, s.refused, s.repeated, bus.countsSummary());
  return kExitOk;
}

}  // namespace

int main(int argc, char** argv) {
  msg::logToStderr("grtc-sim");

  CLI::App app{
      "grtc-sim: the state server. Publishes the scene (GRTC_SCENE) and the authoritative world state\n"
      "(GRTC_WORLD_STATE), executes plans from GRTC_EXEC_REQUEST and reports on GRTC_EXEC_STATUS.\n"
      "Stops cleanly on SIGINT/SIGTERM. Exit codes: 0 stopped by a signal, 2 bad input, 3 internal error."};
  Options opt;
  app.add_option("--scene", opt.scene, "scene MJCF file (docs/scenes.md)")->required();
  app.add_option("--lcm-url", opt.lcm_url, "LCM url (default: $LCM_DEFAULT_URL, else the project's ttl=0 group)");
  app.add_option("--key", opt.key_file, msg::kKeyOptionHelp);
  app.add_option("--id", opt.id, "sender id on the bus (default sim-<host>-<pid>)");
  app.add_option("--state-rate", opt.config.state_rate_hz, "world state re-published at this rate, Hz (0: only on change)")
      ->capture_default_str();
  app.add_option("--scene-period", opt.config.scene_period_s, "scene re-published every this many seconds (0: only at start)")
      ->capture_default_str();
  app.add_option("--executor", opt.config.executor,
                 "sim: execute plans here; bridge: grtc-bridge executes, observed states are adopted")
      ->capture_default_str();
  app.add_option("--pace", opt.config.pace, "execution speed: 0 as fast as possible, 1 real time, 2 twice real time")
      ->capture_default_str();
  app.add_option("--state-file", opt.config.state_file,
                 "resume from this file if it holds a state of the scene; rewritten after every change");
  return runTool("grtc-sim", app, argc, argv, [&] { return run(opt); });
}
