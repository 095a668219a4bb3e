// grtc-bus-fuzz: publish hostile datagrams on the GRTC channels, to check that
// every process drops them, counts them and keeps running (ARCHITECTURE.md,
// "Rules every process keeps"). The datagrams and what they are:
// messaging/fuzz (grtc/fuzz/bus_fuzzer.h); with --mutate, bit-flipped copies
// of what it hears (grtc/fuzz/mutator.h).
#include <CLI/CLI.hpp>
#include <fmt/format.h>

#include <chrono>
#include <optional>
#include <thread>

#include "grtc/common/errors.h"
#include "grtc/common/stop_signals.h"
#include "grtc/common/tool_main.h"
#include "grtc/fuzz/bus_fuzzer.h"
#include "grtc/fuzz/mutator.h"
#include "grtc/messaging/auth.h"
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
  std::string key_file;
  bool mutate = false;
};

/// --mutate: a bit-flipped copy of every datagram heard, until --count copies or a signal.
int runMutate(const Options& opt, msg::Bus& bus, const std::string& url, const msg::BusAuth& auth) {
  fuzz::Mutator mutator(opt.seed, auth.key);
  long long refused = 0;
  msg::RawBus& raw = bus.raw();
  msg::Subscription sub = raw.subscribe("GRTC_.*", [&](const msg::RawMessage& m) {
    if (mutator.made() >= opt.count) return;
    if (const auto copy = mutator.copyOf(m.channel, m.data, m.size))
      if (!raw.publish(std::string(m.channel), copy->data(), copy->size())) ++refused;
  });
  installStopSignals();
  const auto t0 = std::chrono::steady_clock::now();
  while (!stopRequested() && mutator.made() < opt.count) raw.handle(100);
  const double elapsed = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  fmt::print("grtc-bus-fuzz --mutate: heard {} datagrams, sent {} bit-flipped copies ({}) on {} (seed {}) in {:.2f} s{}\n",
             mutator.heard(), mutator.made(), auth.key ? "signed with --key" : "unsigned", url, opt.seed, elapsed,
             refused ? fmt::format(", {} refused by LCM", refused) : "");
  return kExitOk;
}

int run(const Options& opt) {
  if (opt.count < 0) throw InputError(fmt::format("--count: must not be negative, got {}", opt.count));
  requirePositive(opt.rate_hz, "--rate");
  if (opt.mutate && !opt.channels.empty())
    throw InputError("--channels: not with --mutate (it copies every GRTC channel)");
  std::optional<fuzz::BusFuzzer> made;  // the flags checked before anything is logged
  if (!opt.mutate) made.emplace(opt.seed, opt.channels);
  msg::logToStderr("grtc-bus-fuzz");
  const msg::BusAuth auth = msg::labAuth(opt.key_file);
  const std::string url = msg::resolveUrl(opt.url);
  msg::Bus bus(msg::connect(url), msg::instanceId("fuzz"), systemClock(), auth);
  if (opt.mutate) return runMutate(opt, bus, url, auth);
  fuzz::BusFuzzer& fuzzer = *made;
  long long refused = 0;
  const auto t0 = std::chrono::steady_clock::now();
  while (fuzzer.total() < opt.count) {
    const auto due = t0 + std::chrono::duration<double>(static_cast<double>(fuzzer.total()) / opt.rate_hz);
    const fuzz::Datagram d = fuzzer.next();
    std::this_thread::sleep_until(due);
    if (auth.key) {  // hostile but signed: what reaches the decoders of nodes that hold the key
      const std::vector<uint8_t> b = msg::signDatagram(*auth.key, d.channel, d.bytes.data(), d.bytes.size());
      if (!bus.publishRaw(d.channel, b.data(), b.size())) ++refused;
    } else if (!bus.publishRaw(d.channel, d.bytes.data(), d.bytes.size())) {
      ++refused;
    }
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
      "them and keep running. Seeded: the same seed sends the same datagrams. With --key they are signed\n"
      "(they then reach the decoders of nodes holding that key); --mutate instead republishes a\n"
      "bit-flipped copy of every datagram it hears (forged, mostly well-formed messages).\n"
      "Exit codes: 0 sent, 2 bad input (a flag, no bus at the url), 3 internal error."};
  Options opt;
  app.add_option("--lcm-url", opt.url, "LCM url (default: $LCM_DEFAULT_URL, else the project's udpm://239.255.76.91:7691?ttl=0)");
  app.add_option("--count", opt.count, "datagrams to send (--mutate: copies, or until SIGINT/SIGTERM)")
      ->capture_default_str();
  app.add_option("--seed", opt.seed, "random seed")->capture_default_str();
  app.add_option("--rate", opt.rate_hz, "datagrams per second")->capture_default_str();
  app.add_option("--channels", opt.channels,
                 "comma-separated regular expressions matching whole channel names (default: every GRTC channel)");
  app.add_option("--key", opt.key_file, msg::kKeyOptionHelp);
  app.add_flag("--mutate", opt.mutate, "republish a bit-flipped copy of every datagram heard on GRTC_.*");
  return runTool("grtc-bus-fuzz", app, argc, argv, [&] { return run(opt); });
}
