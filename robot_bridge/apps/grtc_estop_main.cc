// grtc-estop: engages or resets the e-stop (GRTC_ESTOP). The message is sent
// a few times: LCM is best effort and an e-stop must arrive.
#include <CLI/CLI.hpp>
#include <fmt/format.h>

#include <chrono>
#include <thread>

#include "grtc/common/errors.h"
#include "grtc/common/tool_main.h"
#include "grtc/messaging/auth.h"
#include "grtc/messaging/bus.h"
#include "grtc/messaging/lcm_bus.h"
#include "grtc/messaging/channels.h"
#include "grtc_msgs/estop_t.hpp"

int main(int argc, char** argv) {
  using namespace grtc;
  CLI::App app{"grtc-estop: engage (halt the robot, latched) or reset the e-stop of every grtc-bridge on the bus.\n"
               "Exit codes: 0 sent, 2 bad input, 3 internal error."};
  std::string command, reason, lcm_url, key_file;
  int repeats = 5;
  app.add_option("command", command, "engage or reset")->required()->check(CLI::IsMember({"engage", "reset"}));
  app.add_option("--reason", reason, "recorded in the bridge's log");
  app.add_option("--repeat", repeats, "send this many times, 20 ms apart")->capture_default_str()->check(CLI::Range(1, 100));
  app.add_option("--lcm-url", lcm_url, "default $LCM_DEFAULT_URL or " + std::string(msg::kProjectUrl));
  app.add_option("--key", key_file,
                 std::string(msg::kKeyOptionHelp) + "; a bridge with a key obeys an unsigned engage, never an unsigned reset");
  return runTool("grtc-estop", app, argc, argv, [&] {
    msg::logToStderr("grtc-estop");
    msg::Bus bus(msg::connect(msg::resolveUrl(lcm_url)), msg::instanceId("estop"), systemClock(), msg::labAuth(key_file));
    for (int i = 0; i < repeats; ++i) {
      grtc_msgs::estop_t m;
      m.command = command == "engage" ? grtc_msgs::estop_t::COMMAND_ENGAGE : grtc_msgs::estop_t::COMMAND_RESET;
      m.reason = reason;
      bus.publish(msg::channel::kEstop, m);
      std::this_thread::sleep_for(std::chrono::milliseconds(20));
    }
    fmt::print("e-stop {} sent\n", command);
    return kExitOk;
  });
}
