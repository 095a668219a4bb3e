// Error types and process exit codes shared by every GRTC tool.
//
// Library code throws; each tool's main() maps exceptions to these codes, so
// scripts can tell "bad input" from "planning found nothing" from "a bug".
#pragma once

#include <cmath>
#include <stdexcept>
#include <string>

namespace grtc {

/// Documented exit codes (see each tool's --help and docs/cli.md).
enum ExitCode : int {
  kExitOk = 0,          ///< success (for planners: an exact, verified plan)
  kExitNoSolution = 1,  ///< ran correctly, but found no verified solution
  kExitBadInput = 2,    ///< a file, flag or value was rejected before work started
  kExitInternal = 3,    ///< unexpected failure (a bug): please report it
  kExitUnavailable = 4, ///< a process it needs (state server, workers) did not answer in time
};

/// Input the user can fix: a missing file, an invalid scene, a bad value.
/// The message is one line and names the file, element or field at fault.
class InputError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// Throws InputError "<field> must be a positive number, got <value>" unless
/// `value` is finite and > 0.
inline void requirePositive(double value, const char* field) {
  if (!std::isfinite(value) || value <= 0)
    throw InputError(std::string(field) + " must be a positive number, got " + std::to_string(value));
}

}  // namespace grtc
