// The console without a terminal: commands read line by line (a --script
// file or stdin), each status message printed to the output, and `wait` to
// let the session react.
//
// Lines: any ConsoleModel command (push, reach, suggest, accept, cancel, snap,
// help, quit), blank lines and '#' comments, and
//   wait guidance|succeeded|failed|STATE [TIMEOUT_S]   (default 60 s)
// which handles the bus until the session reaches that state ("guidance":
// waits for guidance on an action the console has not answered yet). Commands
// that need the world (push, reach, accept, snap) first wait up to the ready
// timeout for a scene and a world state.
#pragma once

#include <functional>
#include <iosfwd>
#include <string>

#include "grtc/console/console_model.h"

namespace grtc::console {

class ScriptRunner {
 public:
  /// `pump(ms)`: handle the bus for up to ms milliseconds (updates the model).
  ScriptRunner(ConsoleModel& model, std::function<void(int)> pump, std::ostream& out, NowFn now = {},
               double ready_timeout_s = 10.0);

  /// Runs every line. Returns 0, or 1 when a wait timed out, the session failed
  /// or ended in another state than the one waited for. Throws InputError
  /// "<label>:<line>: ..." for a line that is not a command or is rejected.
  int run(std::istream& in, const std::string& label);

 private:
  bool waitFor(const std::string& state, double timeout_s, std::string& why);
  bool waitReady(std::string& why);

  ConsoleModel& model_;
  std::function<void(int)> pump_;
  std::ostream& out_;
  NowFn now_;
  double ready_timeout_s_;
};

}  // namespace grtc::console
