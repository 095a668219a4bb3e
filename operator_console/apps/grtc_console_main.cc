// grtc-console: the operator of GRTC-HITL. Shows the shelf, the session and
// the coordinator's suggestion; sends the operator's actions on GRTC_ACTION
// (docs/console.md). Full screen (ncurses) by default; --script FILE or
// --stdin read commands instead, without a terminal.
#include <CLI/CLI.hpp>
#include <fmt/format.h>
#include <spdlog/sinks/basic_file_sink.h>
#include <spdlog/spdlog.h>

#include <fstream>
#include <iostream>

#include "grtc/common/errors.h"
#include "grtc/common/stop_signals.h"
#include "grtc/common/tool_main.h"
#include "grtc/console/console_model.h"
#include "grtc/console/console_node.h"
#include "grtc/console/script_runner.h"
#include "grtc/console/tui.h"
#include "grtc/messaging/auth.h"
#include "grtc/messaging/bus.h"
#include "grtc/messaging/lcm_bus.h"

namespace {

using namespace grtc;

struct Options {
  std::string lcm_url;
  std::string key_file;
  std::string session_id;
  std::string script;
  bool use_stdin = false;
  std::string snap_dir = ".";
  std::string log_file;
};

int run(const Options& opt) {
  const bool scripted = opt.use_stdin || !opt.script.empty();
  std::ifstream script;
  if (!opt.script.empty()) {
    script.open(opt.script);
    if (!script) throw InputError(fmt::format("--script {}: cannot open", opt.script));
  }
  // The full screen owns the terminal: logs go to a file (or nowhere).
  if (scripted)
    msg::logToStderr("console");
  else if (!opt.log_file.empty())
    spdlog::set_default_logger(spdlog::basic_logger_mt("console", opt.log_file, true));
  else
    spdlog::set_level(spdlog::level::off);

  msg::Bus bus(msg::connect(msg::resolveUrl(opt.lcm_url)), msg::instanceId("console"), systemClock(),
               msg::labAuth(opt.key_file));
  console::ConsoleOptions copt;
  copt.session_id = opt.session_id;
  copt.snap_dir = opt.snap_dir;
  console::ConsoleNode node(bus, copt);
  console::ConsoleModel& model = node.model();
  installStopSignals();
  auto pump = [&node](int ms) {
    if (!stopRequested()) node.pump(ms);
  };

  if (!scripted) {
    console::runTui(model, pump, [] { return stopRequested(); });
    return kExitOk;
  }
  console::ScriptRunner runner(model, pump, std::cout, [&model] { return model.now(); });
  const int code = opt.use_stdin ? runner.run(std::cin, "stdin") : runner.run(script, opt.script);
  if (stopRequested()) return kExitNoSolution;
  return code;
}

}  // namespace

int main(int argc, char** argv) {
  Options opt;
  CLI::App app{
      "grtc-console: the operator console of GRTC-HITL (docs/console.md).\n"
      "Exit codes: 0 ok, 1 a scripted wait timed out or the session failed, 2 bad input\n"
      "(flags, a script line: file and line named), 3 internal error."};
  app.add_option("--lcm-url", opt.lcm_url, "default $LCM_DEFAULT_URL or " + std::string(msg::kProjectUrl));
  app.add_option("--key", opt.key_file, msg::kKeyOptionHelp);
  app.add_option("--session-id", opt.session_id, "follow only this session (default: the latest)");
  auto* script = app.add_option("--script", opt.script, "run the commands of FILE, no terminal");
  app.add_flag("--stdin", opt.use_stdin, "run commands read from stdin, no terminal")->excludes(script);
  app.add_option("--snap-dir", opt.snap_dir, "where 'p' and relative 'snap' files go")->capture_default_str();
  app.add_option("--log-file", opt.log_file, "full-screen mode: process log here (default: none)");
  return runTool("grtc-console", app, argc, argv, [&] { return run(opt); });
}
