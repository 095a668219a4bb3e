// grtc-replay: read a session's LCM log: its timeline, per-channel statistics,
// and (--replan) re-solve every successful planning request from its seed and
// compare the plans bit for bit.
#include <CLI/CLI.hpp>
#include <fmt/format.h>

#include <cstdio>

#include "grtc/common/errors.h"
#include "grtc/common/tool_main.h"
#include "grtc/replay/session_replay.h"

namespace {

using namespace grtc;

struct Options {
  std::string log;
  bool replan = false;
  bool stats = false;
  bool json = false;
  double time_factor = 1.0;
};

int run(const Options& opt) {
  requirePositive(opt.time_factor, "--time-factor");
  replay::ReplayOptions options;
  options.replan = opt.replan;
  options.replan_time_factor = opt.time_factor;
  if (!opt.json)
    options.on_replan = [](const replay::ReplanOutcome& o) {
      fmt::print("{}\n", replay::replanLine(o));
      std::fflush(stdout);
    };
  const replay::ReplayReport report = replay::replayLog(opt.log, options);
  if (opt.json) {
    fmt::print("{}\n", replay::summaryJson(report).dump());
  } else {
    if (!opt.replan && !opt.stats) fmt::print("{}", replay::timelineText(report));
    if (opt.stats) fmt::print("{}\n", replay::statsTable(report));
    fmt::print("{}\n", replay::summaryLine(report));
  }
  return report.exitCode();
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{
      "grtc-replay: read a GRTC session log (LCM log file written by the coordinator or lcm-logger).\n"
      "Prints the session's timeline (scene, session states, plan requests and results, cancels,\n"
      "executions, workers appearing and disappearing, the outcome) and a summary line. Malformed or\n"
      "invalid events are counted and skipped. --stats prints a per-channel table instead of the\n"
      "timeline, --replan re-solves each successful request from its start state and seed and\n"
      "compares the plans exactly.\n"
      "Exit codes: 0 log read (with --replan: every replanned request reproduced), 1 with --replan:\n"
      "a plan differs or nothing could be replanned, 2 bad input (missing or unreadable log),\n"
      "3 internal error."};
  Options opt;
  app.add_option("log", opt.log, "the LCM log file")->required();
  app.add_flag("--replan", opt.replan, "re-solve every request with a successful result and compare the plans");
  app.add_flag("--stats", opt.stats,
               "per channel: messages, malformed/invalid/duplicate, bytes, mean and max size, rate (Markdown)");
  app.add_flag("--json", opt.json, "print the summary as one JSON object on stdout instead of text");
  app.add_option("--time-factor", opt.time_factor,
                 "multiply each request's budget by this when replanning (a slower machine)")
      ->capture_default_str();
  return runTool("grtc-replay", app, argc, argv, [&] { return run(opt); });
}
