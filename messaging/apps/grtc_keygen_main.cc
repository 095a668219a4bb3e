// grtc-keygen: writes a fresh lab key (messaging/bus auth.h; docs/distributed.md,
// "The lab key").
#include <CLI/CLI.hpp>
#include <fmt/format.h>

#include "grtc/common/errors.h"
#include "grtc/common/tool_main.h"
#include "grtc/messaging/auth.h"

int main(int argc, char** argv) {
  using namespace grtc;
  CLI::App app{
      "grtc-keygen: writes a fresh lab key (32 random bytes as one line of 64 hex digits) to OUT with mode\n"
      "0600. Every process of a system takes the same key (--key OUT or GRTC_KEY_FILE=OUT) and then signs\n"
      "what it publishes and ignores what is not signed with it. The key is not printed.\n"
      "Exit codes: 0 written, 2 bad input (OUT exists without --force, cannot be written), 3 internal error."};
  std::string out;
  bool force = false;
  app.add_option("OUT", out, "the key file to create")->required();
  app.add_flag("--force", force, "overwrite OUT if it exists");
  return runTool("grtc-keygen", app, argc, argv, [&] {
    msg::LabKey::generate().writeFile(out, force);
    fmt::print("lab key written to {} (mode 0600)\n", out);
    return kExitOk;
  });
}
