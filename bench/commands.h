// Each grtc-bench subcommand registers itself from its own file.
#pragma once

#include <CLI/CLI.hpp>

namespace grtc::bench {

/// Thrown by a subcommand that ran to its end but must exit non-zero (its
/// messages are already printed); main() returns `code`.
struct CommandExit {
  int code;
};

/// `grtc-bench physics` (physics_command.cc).
void addPhysicsCommand(CLI::App& app);
/// `grtc-bench propagation` (propagation_command.cc).
void addPropagationCommand(CLI::App& app);
/// `grtc-bench run` and the hidden `run-one` (run_command.cc).
void addRunCommands(CLI::App& app);
/// `grtc-bench report` (report_command.cc).
void addReportCommand(CLI::App& app);

}  // namespace grtc::bench
