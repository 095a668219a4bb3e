// grtc-bench: measurements behind BENCHMARKS.md. Each subcommand lives in its
// own file and registers itself here (commands.h).
#include <CLI/CLI.hpp>
#include <fmt/format.h>

#include <cstdio>
#include <exception>

#include "commands.h"
#include "grtc/common/errors.h"

int main(int argc, char** argv) {
  CLI::App app{"grtc-bench: GRTC measurements (see BENCHMARKS.md)"};
  app.footer("Exit codes: 0 ok, 2 bad input (flags, scene file), 3 internal error.");
  app.require_subcommand(1);
  grtc::bench::addPhysicsCommand(app);
  grtc::bench::addPropagationCommand(app);
  grtc::bench::addRunCommands(app);
  grtc::bench::addReportCommand(app);
  try {
    app.parse(argc, argv);  // runs the chosen subcommand's callback
  } catch (const CLI::ParseError& e) {
    const int rc = app.exit(e);  // prints help or the parse error
    return rc == 0 ? grtc::kExitOk : grtc::kExitBadInput;
  } catch (const grtc::bench::CommandExit& e) {
    return e.code;
  } catch (const grtc::InputError& e) {
    fmt::print(stderr, "grtc-bench: {}\n", e.what());
    return grtc::kExitBadInput;
  } catch (const std::exception& e) {
    fmt::print(stderr, "grtc-bench: internal error: {}\n", e.what());
    return grtc::kExitInternal;
  }
  return grtc::kExitOk;
}
