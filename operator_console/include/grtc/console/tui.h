// The console's full-screen terminal interface (ncurses): draws
// renderScreen() on every pass, maps keys and mouse clicks to the model.
// The terminal is restored when it returns, throws, or `stop` turns true
// (the app sets it on SIGINT/SIGTERM).
#pragma once

#include <functional>

#include "grtc/console/console_model.h"

namespace grtc::console {

/// Loop: pump(30) (handle the bus up to 30 ms), one key with a 30 ms timeout,
/// redraw; until the model asks to quit or `stop()` holds. Throws
/// std::runtime_error when stdin/stdout is not a terminal.
void runTui(ConsoleModel& model, const std::function<void(int)>& pump, const std::function<bool()>& stop);

}  // namespace grtc::console
