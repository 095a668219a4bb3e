#include "grtc/console/script_runner.h"

#include <fmt/format.h>

#include <chrono>
#include <cmath>
#include <istream>
#include <ostream>
#include <sstream>
#include <vector>

#include "grtc/common/errors.h"
#include "grtc/messaging/validate.h"

namespace grtc::console {
namespace {

double steadySeconds() { return secondsOf(systemClock()); }

}  // namespace

ScriptRunner::ScriptRunner(ConsoleModel& model, std::function<void(int)> pump, std::ostream& out, NowFn now,
                           double ready_timeout_s)
    : model_(model),
      pump_(std::move(pump)),
      out_(out),
      now_(now ? std::move(now) : NowFn(steadySeconds)),
      ready_timeout_s_(ready_timeout_s) {}

bool ScriptRunner::waitReady(std::string& why) {
  const double t0 = now_();
  while (!(model_.scene() && model_.world())) {
    if (now_() - t0 > ready_timeout_s_) {
      why = fmt::format("no scene and world state within {:.0f} s", ready_timeout_s_);
      return false;
    }
    pump_(30);
  }
  return true;
}

bool ScriptRunner::waitFor(const std::string& state, double timeout_s, std::string& why) {
  const double t0 = now_();
  for (;;) {
    const std::string now_state = model_.sessionState();
    if (state == "guidance" ? model_.awaitingGuidance() : now_state == state) return true;
    if (msg::isFinalSessionState(now_state)) {
      const auto& st = model_.status();
      why = fmt::format("session {} ended '{}'{} while waiting for '{}'", model_.sessionId(), now_state,
                        st && !st->failure_reason.empty() ? " (" + st->failure_reason + ")" : "", state);
      return false;
    }
    if (now_() - t0 > timeout_s) {
      why = fmt::format("wait {}: timed out after {:.1f} s (state '{}')", state, timeout_s, now_state);
      return false;
    }
    pump_(30);
  }
}

int ScriptRunner::run(std::istream& in, const std::string& label) {
  std::string line;
  int line_no = 0;
  while (std::getline(in, line)) {
    ++line_no;
    const auto hash = line.find('#');
    if (hash != std::string::npos) line.resize(hash);
    std::istringstream words(line);
    std::vector<std::string> w;
    for (std::string s; words >> s;) w.push_back(s);
    if (w.empty()) continue;
    auto bad = [&](const std::string& why) { return InputError(fmt::format("{}:{}: {}", label, line_no, why)); };
    pump_(0);
    std::string why;
    if (w[0] == "wait") {
      if (w.size() < 2 || w.size() > 3) throw bad("usage: wait STATE [TIMEOUT_S]");
      double timeout_s = 60;
      if (w.size() == 3) {
        try {
          size_t used = 0;
          timeout_s = std::stod(w[2], &used);
          if (used != w[2].size() || !std::isfinite(timeout_s) || timeout_s < 0) throw std::invalid_argument("");
        } catch (const std::exception&) {
          throw bad(fmt::format("wait: timeout '{}' is not a non-negative number", w[2]));
        }
      }
      if (!waitFor(w[1], timeout_s, why)) {
        out_ << why << std::endl;
        return 1;
      }
      out_ << msg::printable(fmt::format("session {}: {}", model_.sessionId(), model_.sessionState())) << std::endl;
      continue;
    }
    const bool needs_world = w[0] == "push" || w[0] == "reach" || w[0] == "accept" || w[0] == "snap";
    if (needs_world && !waitReady(why)) {
      out_ << why << std::endl;
      return 1;
    }
    if (w[0] == "accept") {  // the suggestion may still be on its way
      const double t0 = now_();
      while (!model_.suggestion() && now_() - t0 < ready_timeout_s_) pump_(30);
      if (model_.suggestion() && !model_.suggestionShown()) model_.onCommand("suggest");
    }
    const bool ok = model_.onCommand(line);
    out_ << msg::printable(model_.message()) << std::endl;
    if (!ok) throw bad(model_.message());
    if (model_.quitRequested()) break;
  }
  for (int i = 0; i < 3; ++i) pump_(10);
  return model_.sessionState() == "failed" ? 1 : 0;
}

}  // namespace grtc::console
