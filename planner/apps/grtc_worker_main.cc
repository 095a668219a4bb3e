// grtc-worker: one planning worker on the bus (docs/worker.md).
#include <CLI/CLI.hpp>
#include <fmt/format.h>
#include <spdlog/spdlog.h>

#include <atomic>
#include <csignal>
#include <cstdio>

#include "grtc/common/errors.h"
#include "grtc/common/stop_signals.h"
#include "grtc/common/tool_main.h"
#include "grtc/messaging/auth.h"
#include "grtc/messaging/bus.h"
#include "grtc/messaging/lcm_bus.h"
#include "grtc/worker/worker.h"

namespace {

using namespace grtc;

struct Options {
  std::string lcm_url;
  std::string key_file;
  std::string id;
  double heartbeat_hz = 4.0;
  double scene_wait_s = 10.0;
};

int run(const Options& opt) {
  requirePositive(opt.heartbeat_hz, "--heartbeat-hz");
  if (opt.heartbeat_hz > 1000) throw InputError(fmt::format("--heartbeat-hz must be at most 1000, got {}", opt.heartbeat_hz));
  requirePositive(opt.scene_wait_s, "--scene-wait");
  worker::WorkerConfig config;
  config.heartbeat_hz = opt.heartbeat_hz;
  config.scene_wait_s = opt.scene_wait_s;
  const std::string id = opt.id.empty() ? msg::instanceId("worker") : opt.id;
  if (id.size() > msg::MessageLimits::kMaxId)
    throw InputError(fmt::format("--id: {} bytes, at most {}", id.size(), msg::MessageLimits::kMaxId));
  msg::logToStderr("grtc-worker");
  const std::string url = msg::resolveUrl(opt.lcm_url);
  auto lcm = msg::connect(url);
  msg::Bus bus(lcm, id, systemClock(), msg::labAuth(opt.key_file));
  installStopSignals();
  {
    worker::Worker w(bus, id, config);
    spdlog::info("{}: listening on {} (heartbeat {:g} Hz)", id, url, config.heartbeat_hz);
    msg::runNode(bus, w, stopFlag());  // until SIGINT/SIGTERM: then shutdown()
  }
  fmt::print(stderr, "grtc-worker {}: {}\n", id, bus.countsSummary());
  return kExitOk;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{
      "grtc-worker: plans the subproblems a coordinator sends it over LCM, one at a time, and answers with\n"
      "progress, results and heartbeats (docs/worker.md). Stops on SIGINT/SIGTERM.\n"
      "Exit codes: 0 stopped by a signal, 2 bad input (flags, no bus), 3 internal error."};
  Options opt;
  app.add_option("--lcm-url", opt.lcm_url, "LCM url (default: $LCM_DEFAULT_URL, else the project's ttl=0 group)");
  app.add_option("--key", opt.key_file, msg::kKeyOptionHelp);
  app.add_option("--id", opt.id, "worker id on the bus (default: worker-<host>-<pid>)");
  app.add_option("--heartbeat-hz", opt.heartbeat_hz, "heartbeat rate")->capture_default_str();
  app.add_option("--scene-wait", opt.scene_wait_s, "seconds a request waits for its scene before 'unknown_scene'")
      ->capture_default_str();
  return runTool("grtc-worker", app, argc, argv, [&] { return run(opt); });
}
