// The shared tail of every tool's main(): parse, run, map exceptions to the
// documented exit codes (errors.h), one line on stderr prefixed by the tool.
#pragma once

#include <CLI/CLI.hpp>
#include <fmt/format.h>

#include <cstdio>
#include <exception>
#include <functional>

#include "grtc/common/errors.h"

namespace grtc {

inline int runTool(const char* tool, CLI::App& app, int argc, char** argv, const std::function<int()>& run) {
  try {
    app.parse(argc, argv);
  } catch (const CLI::CallForHelp& e) {
    return app.exit(e);
  } catch (const CLI::ParseError& e) {
    fmt::print(stderr, "{}: {}\n", tool, e.what());
    return kExitBadInput;
  }
  try {
    return run();
  } catch (const InputError& e) {
    fmt::print(stderr, "{}: {}\n", tool, e.what());
    return kExitBadInput;
  } catch (const std::exception& e) {
    fmt::print(stderr, "{}: internal error: {}\n", tool, e.what());
    return kExitInternal;
  }
}

}  // namespace grtc
