// grtc-bus-fuzz: publish hostile datagrams on the GRTC channels, to check that
// every process drops them, counts them and keeps running (ARCHITECTURE.md,
// "Rules every process keeps"). The datagrams and what they are:
// messaging/fuzz (grtc/fuzz/bus_fuzzer.h).
#include <CLI/CLI.hpp>
#include <fmt/format.h>

#include <chrono>
#include <thread>

#include "grtc/common/errors.h"
#include "grtc/common/tool_main.h"
#include "grtc/fuzz/bus_fuzzer.h"
#include "grtc/messaging/bus.h"
#include "grtc/messaging/lcm_bus.h"

namespace {

using namespace grtc;

struct Options {
  std::string url;
  long long count = 1000;
  uint64_t seed = 1;
  double rate_hz = 2000;
  std::string channels;
};

int run(const Options& opt) {
  if (opt.count < 0) throw InputError(fmt::format("--count: must not be negative, got {}", opt.count));
  requirePositive(opt.rate_hz, "--rate");
  fuzz::BusFuzzer fuzzer(opt.seed, opt.channels);
  const std::string url = msg::resolveUrl(opt.url);
  msg::Bus bus(msg::connect(url), msg::instanceId("fuzz"));
  long long refused = 0;
  const auto t0 = std::chrono::steady_clock::now();
  while (fuzzer.total() < opt.count) {
    const auto due = t0 + std::chrono::duration<double>(static_cast<double>(fuzzer.total()) / opt.rate_hz);
    const fuzz::Datagram d = fuzzer.next();
    std::this_thread::sleep_until(due);
    if (!bus.publishRaw(d.channel, d.bytes.data(), d.bytes.size())) ++refused;
  }
  const double elapsed = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  fmt::print("grtc-bus-fuzz: {} datagrams on {} channels, {} (seed {}), in {:.2f} s{}\n", fuzzer.total(),
             fuzzer.channelCount(), url, opt.seed, elapsed, refused ? fmt::format(", {} refused by LCM", refused) : "");
  for (int k = 0; k < fuzz::kKinds; ++k)
    fmt::print("  {:>6}  {}\n", fuzzer.made(static_cast<fuzz::Kind>(k)), fuzz::kindName(static_cast<fuzz::Kind>(k)));
  fmt::print("  digest {:016x} (same seed and options, same datagrams)\n", fuzzer.digest());
  return kExitOk;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{
      "grtc-bus-fuzz: publish hostile datagrams on the GRTC channels (random bytes, right fingerprint and\n"
      "garbage, truncated encodings, huge or negative length fields, NaN/inf/out-of-range values,\n"
      "duplicates). None of them is a valid fresh message: every process should count and drop\n"
      "them and keep running. Seeded: the same seed sends the same datagrams.\n"
      "Exit codes: 0 sent, 2 bad input (a flag, no bus at the url), 3 internal error."};
  Options opt;
  app.add_option("--lcm-url", opt.url, "LCM url (default: $LCM_DEFAULT_URL, else the project's udpm://239.255.76.91:7691?ttl=0)");
  app.add_option("--count", opt.count, "datagrams to send")->capture_default_str();
  app.add_option("--seed", opt.seed, "random seed")->capture_default_str();
  app.add_option("--rate", opt.rate_hz, "datagrams per second")->capture_default_str();
  app.add_option("--channels", opt.channels,
                 "comma-separated regular expressions matching whole channel names (default: every GRTC channel)");
  return runTool("grtc-bus-fuzz", app, argc, argv, [&] { return run(opt); });
}
