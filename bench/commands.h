// Each grtc-bench subcommand registers itself from its own file.
#pragma once

#include <CLI/CLI.hpp>

namespace grtc::bench {

/// `grtc-bench physics` (physics_command.cc).
void addPhysicsCommand(CLI::App& app);
/// `grtc-bench propagation` (propagation_command.cc).
void addPropagationCommand(CLI::App& app);

}  // namespace grtc::bench
