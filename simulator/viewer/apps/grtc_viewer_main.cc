// grtc-viewer: a live MuJoCo window on a session's world. Follows
// GRTC_WORLD_STATE of the state server on the bus (docs/viewer.md).
#include <CLI/CLI.hpp>
#include <fmt/format.h>
#include <spdlog/spdlog.h>

#include <filesystem>

#include "grtc/common/errors.h"
#include "grtc/common/stop_signals.h"
#include "grtc/common/tool_main.h"
#include "grtc/messaging/auth.h"
#include "grtc/messaging/bus.h"
#include "grtc/messaging/lcm_bus.h"
#include "grtc/messaging/node_loop.h"
#include "grtc/render3d/headless_gl.h"
#include "grtc/viewer/glfw_view.h"
#include "grtc/viewer/viewer_node.h"

namespace {

using namespace grtc;

struct Options {
  std::string lcm_url;
  std::string key_file;
  viewer::GlfwViewOptions view;
  bool no_shadows = false;
};

int run(Options& opt) {
  if (!opt.view.screenshot_dir.empty() && !std::filesystem::is_directory(opt.view.screenshot_dir))
    throw InputError(fmt::format("--screenshot-dir {}: not a directory", opt.view.screenshot_dir));
  opt.view.shadows = !opt.no_shadows;
  const std::string url = msg::resolveUrl(opt.lcm_url);
  msg::Bus bus(msg::connect(url), msg::instanceId("viewer"), systemClock(), msg::labAuth(opt.key_file));
  viewer::GlfwView view(opt.view);
  viewer::ViewerNode node(bus, view);
  spdlog::info("window open ({}), following GRTC_WORLD_STATE on {}", view.describe(), url);
  installStopSignals();
  msg::runNode(bus, node, stopFlag());
  spdlog::info("stopped at state {}; {}", node.shownStateId(), bus.countsSummary());
  if (!view.failure().empty()) throw render3d::GlUnavailable(view.failure());
  // A screenshot asked for and never taken (stopped first) is a failed run.
  return !opt.view.screenshot.empty() && !view.done() ? kExitNoSolution : kExitOk;
}

}  // namespace

int main(int argc, char** argv) {
  msg::logToStderr("grtc-viewer");
  CLI::App app{
      "grtc-viewer: MuJoCo's 3D view of a session's world in a window (GLFW), following the state server's\n"
      "GRTC_SCENE and GRTC_WORLD_STATE. Mouse: left drag turns, right drag moves, wheel zooms;\n"
      "Backspace resets the camera, Esc quits. Without a display: xvfb-run grtc-viewer ...\n"
      "Exit codes: 0 closed or stopped (or the screenshot written), 1 stopped before --screenshot was\n"
      "written, 2 bad input or no display/GL context (message on stderr), 3 internal error."};
  Options opt;
  app.add_option("--lcm-url", opt.lcm_url, "LCM url (default: $LCM_DEFAULT_URL, else the project's ttl=0 group)");
  app.add_option("--key", opt.key_file, msg::kKeyOptionHelp);
  app.add_option("--width", opt.view.width, "window width, pixels")->check(CLI::Range(16, 8192))->capture_default_str();
  app.add_option("--height", opt.view.height, "window height, pixels")->check(CLI::Range(16, 8192))->capture_default_str();
  app.add_flag("--no-shadows", opt.no_shadows, "faster frames in software GL");
  app.add_option("--screenshot", opt.view.screenshot, "write the window's picture (PNG) after --frames frames of a state, then exit");
  app.add_option("--frames", opt.view.frames, "frames drawn before --screenshot")->check(CLI::Range(1, 1000))->capture_default_str();
  app.add_option("--screenshot-dir", opt.view.screenshot_dir, "write DIR/state_<id>.png for every state shown");
  return runTool("grtc-viewer", app, argc, argv, [&] { return run(opt); });
}
