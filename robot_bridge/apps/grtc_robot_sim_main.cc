// grtc-robot-sim: the reference driver for grtc-bridge's `lcm` backend, and a
// simulated robot behind it (docs/robot_driver.md). The driver is
// bridge::RobotSimDriver (robot_bridge/include/grtc/bridge/robot_sim_driver.h);
// this main parses the options, builds the bus and runs the node's loop.
#include <CLI/CLI.hpp>
#include <fmt/format.h>
#include <fmt/ranges.h>
#include <spdlog/spdlog.h>

#include <algorithm>
#include <cerrno>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <sstream>
#include <string>

#include "grtc/bridge/perturbation.h"
#include "grtc/bridge/robot_sim_driver.h"
#include "grtc/common/errors.h"
#include "grtc/common/stop_signals.h"
#include "grtc/common/tool_main.h"
#include "grtc/messaging/auth.h"
#include "grtc/messaging/bus.h"
#include "grtc/messaging/lcm_bus.h"
#include "grtc/messaging/node_loop.h"
#include "grtc/sim/scene.h"
#include "grtc/sim/world.h"

namespace {

using namespace grtc;

struct Options {
  std::string scene;
  std::string perturbation = "none";
  unsigned seed = 1;
  bridge::RobotSimConfig driver;
  std::string lcm_url;
  std::string key_file;
  std::string id;
};

std::string readFile(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputError(fmt::format("--scene {}: cannot open ({})", path, std::strerror(errno)));
  std::ostringstream text;
  text << in.rdbuf();
  if (in.bad()) throw InputError(fmt::format("--scene {}: cannot read", path));
  return text.str();
}

int run(Options& opt) {
  bridge::validate(opt.driver);
  const auto presets = bridge::perturbationPresetNames();
  if (std::find(presets.begin(), presets.end(), opt.perturbation) == presets.end())
    throw InputError(fmt::format("--perturbation: unknown preset '{}' ({})", opt.perturbation, fmt::join(presets, ", ")));
  bridge::Perturbation p = bridge::perturbationPreset(opt.perturbation);
  p.seed = opt.seed;
  const std::string mjcf = readFile(opt.scene);
  // The planner's model of the scene (unperturbed): its start state is the
  // state server's, and the robot starts there.
  const sim::Snapshot start_state = sim::World(sim::Scene::loadString(mjcf, opt.scene)).snapshot();
  const std::string url = msg::resolveUrl(opt.lcm_url);
  const std::string id = opt.id.empty() ? msg::instanceId("robot-sim") : opt.id;
  auto lcm = msg::connect(url);
  msg::Bus bus(lcm, id, systemClock(), msg::labAuth(opt.key_file));
  opt.driver.scene_label = opt.scene;
  bridge::RobotSimDriver robot(bus, opt.driver, mjcf, p, start_state);
  installStopSignals();
  const Pose2 start = robot.world().world().robotPose();
  spdlog::info("{}: simulated robot in {} (scene id {}) on {}; twists from {}, mocap on {} at {:g} Hz; physics {:g} ms "
               "steps in real time; command timeout {:.3f} s; base at x {:.4f} y {:.4f} yaw {:.4f}",
               id, opt.scene, robot.sceneId(), url, opt.driver.twist_channel, opt.driver.mocap_channel,
               opt.driver.mocap_rate_hz, 1e3 * robot.timestep(), opt.driver.command_timeout_s, start.x, start.y, start.yaw);
  spdlog::info("perturbation '{}': {}", opt.perturbation, robot.world().describe());
  msg::runNode(bus, robot, stopFlag());
  const auto& s = robot.stats();
  fmt::print(stderr,
             "grtc-robot-sim: stopped: {} commands received ({} stop, {} clamped), {} watchdog stops, {} violations{}, "
             "{} mocap frames, {:.2f} s simulated in {:.2f} s; {}\n",
             s.commands, s.stop_commands, s.clamped, s.watchdog_stops, s.violations,
             s.violation.empty() ? "" : " (first: " + s.violation + ")", s.mocap_frames, s.steps * robot.timestep(),
             s.wall_s, bus.countsSummary());
  return kExitOk;
}

}  // namespace

int main(int argc, char** argv) {
  msg::logToStderr("grtc-robot-sim");
  CLI::App app{
      "grtc-robot-sim: the reference robot driver for grtc-bridge --backend lcm, driving a simulated robot in real time\n"
      "(MuJoCo). Takes base-frame twists (robot_twist_t on GRTC_ROBOT_TWIST), stops the base when a command expires\n"
      "(min(valid_for_s, --command-timeout)) or says stop, and publishes motion-capture poses (mocap_t on GRTC_MOCAP:\n"
      "body 'robot' and every object). docs/robot_driver.md.\n"
      "Exit codes: 0 stopped by a signal, 2 bad input, 3 internal error."};
  Options opt;
  app.add_option("--scene", opt.scene, "scene MJCF file: the robot and objects start at its start state")->required();
  app.add_option("--perturbation", opt.perturbation, "none, mild or strong: how the world differs from the planner's (docs/real_world.md)")
      ->capture_default_str();
  app.add_option("--seed", opt.seed, "seed of the perturbation's draws")->capture_default_str();
  app.add_option("--twist-channel", opt.driver.twist_channel, "robot_twist_t in")->capture_default_str();
  app.add_option("--mocap-channel", opt.driver.mocap_channel, "mocap_t out")->capture_default_str();
  app.add_option("--mocap-rate", opt.driver.mocap_rate_hz, "mocap frames per second, Hz")->capture_default_str();
  app.add_option("--command-timeout", opt.driver.command_timeout_s,
                 "watchdog: a command holds at most this long (or its valid_for_s if smaller), s")
      ->capture_default_str();
  app.add_option("--max-linear", opt.driver.max_linear_mps, "the base's own limit |(vx, vy)|, m/s (beyond: scaled down)")
      ->capture_default_str();
  app.add_option("--max-angular", opt.driver.max_angular_rps, "the base's own limit |wz|, rad/s (beyond: clamped)")
      ->capture_default_str();
  app.add_option("--pose-log", opt.driver.pose_log,
                 "write the base pose of every mocap frame and the command held to this file (one line per frame)");
  app.add_option("--lcm-url", opt.lcm_url, "default $LCM_DEFAULT_URL or " + std::string(msg::kProjectUrl));
  app.add_option("--key", opt.key_file, msg::kKeyOptionHelp);
  app.add_option("--id", opt.id, "sender id on the bus (default robot-sim-<host>-<pid>)");
  return runTool("grtc-robot-sim", app, argc, argv, [&] { return run(opt); });
}
