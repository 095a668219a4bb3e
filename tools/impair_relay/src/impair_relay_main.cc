// grtc-impair-relay: forwards one UDP multicast group (LCM's udpm) between lab segments,
// applying each destination link's delay, jitter, duplication and reordering (impairer.h).
// scripts/lab.sh runs it in the lab's router namespace; docs/distributed.md, "A lab on one
// machine". Loss is not done here: nftables drops IP fragments in the hosts' namespaces.
#include <arpa/inet.h>
#include <net/if.h>
#include <netinet/in.h>
#include <poll.h>
#include <sys/socket.h>
#include <unistd.h>

#include <CLI/CLI.hpp>
#include <fmt/format.h>

#include <cerrno>
#include <chrono>
#include <csignal>
#include <cstring>
#include <vector>

#include "grtc/common/errors.h"
#include "grtc/common/stop_signals.h"
#include "grtc/common/tool_main.h"
#include "grtc/impair/impairer.h"

namespace {

using namespace grtc;
using namespace grtc::impair;

volatile std::sig_atomic_t g_reload = 0;
volatile std::sig_atomic_t g_report = 0;
extern "C" void onReload(int) { g_reload = 1; }
extern "C" void onReport(int) { g_report = 1; }

void installSignal(int sig, void (*handler)(int)) {
  struct sigaction sa = {};
  sa.sa_handler = handler;
  sigemptyset(&sa.sa_mask);
  sigaction(sig, &sa, nullptr);
}

// One socket per segment: bound to the segment's device, so it hears only that segment,
// and sending out of it only (multicast loop off: the relay never hears itself).
int openSegmentSocket(const Segment& segment, in_addr group, int port) {
  const unsigned ifindex = if_nametoindex(segment.device.c_str());
  if (ifindex == 0) throw InputError(fmt::format("segment {}: no interface '{}'", segment.name, segment.device));
  const int fd = socket(AF_INET, SOCK_DGRAM | SOCK_CLOEXEC, 0);
  if (fd < 0) throw std::runtime_error(fmt::format("socket: {}", std::strerror(errno)));
  auto must = [&](int rc, const char* what) {
    if (rc != 0)
      throw InputError(fmt::format("segment {} on {}: {}: {}", segment.name, segment.device, what, std::strerror(errno)));
  };
  const int one = 1, zero = 0, ttl = 1;
  must(setsockopt(fd, SOL_SOCKET, SO_REUSEADDR, &one, sizeof one), "SO_REUSEADDR");
  must(setsockopt(fd, SOL_SOCKET, SO_BINDTODEVICE, segment.device.c_str(), segment.device.size()), "SO_BINDTODEVICE");
  // Bursts of scene and state messages: a large buffer (as root; else what rmem_max allows).
  const int buf = 4 << 20;
  if (setsockopt(fd, SOL_SOCKET, SO_RCVBUFFORCE, &buf, sizeof buf) != 0)
    setsockopt(fd, SOL_SOCKET, SO_RCVBUF, &buf, sizeof buf);
  sockaddr_in addr = {};
  addr.sin_family = AF_INET;
  addr.sin_port = htons(static_cast<uint16_t>(port));
  addr.sin_addr = group;
  must(bind(fd, reinterpret_cast<sockaddr*>(&addr), sizeof addr), "bind");
  ip_mreqn mreq = {};
  mreq.imr_multiaddr = group;
  mreq.imr_ifindex = static_cast<int>(ifindex);
  must(setsockopt(fd, IPPROTO_IP, IP_ADD_MEMBERSHIP, &mreq, sizeof mreq), "joining the group");
  must(setsockopt(fd, IPPROTO_IP, IP_MULTICAST_IF, &mreq, sizeof mreq), "IP_MULTICAST_IF");
  must(setsockopt(fd, IPPROTO_IP, IP_MULTICAST_LOOP, &zero, sizeof zero), "IP_MULTICAST_LOOP");
  must(setsockopt(fd, IPPROTO_IP, IP_MULTICAST_TTL, &ttl, sizeof ttl), "IP_MULTICAST_TTL");
  must(setsockopt(fd, IPPROTO_IP, IP_MULTICAST_ALL, &zero, sizeof zero), "IP_MULTICAST_ALL");
  return fd;
}

std::string describe(const LinkImpairment& l) {
  if (l == LinkImpairment{}) return "none";
  return fmt::format("delay {} ms +- {} ms, dup {}, reorder {} (gap {} ms)", l.delay_ms, l.jitter_ms, l.dup, l.reorder,
                     l.reorder_gap_ms);
}

void printConfig(const RelayConfig& config) {
  for (const auto& s : config.segments)
    fmt::print(stderr, "grtc-impair-relay: segment {} on {}: {}\n", s.name, s.device, describe(s.link));
  for (const auto& [a, b] : config.cuts)
    fmt::print(stderr, "grtc-impair-relay: cut {} <-> {}\n", config.segments[a].name, config.segments[b].name);
}

void printCounts(Impairer& impairer) {
  const auto& segments = impairer.config().segments;
  for (std::size_t i = 0; i < segments.size(); ++i) {
    const SegmentCounts& c = impairer.counts()[i];
    fmt::print(stderr,
               "grtc-impair-relay: {}: received {}; delivered to it {}, duplicated {}, reordered {}, cut {}, "
               "overflow {}, send errors {}\n",
               segments[i].name, c.received, c.forwarded, c.duplicated, c.reordered, c.cut, c.overflow, c.send_errors);
  }
}

int run(const std::string& config_file, const std::string& group_text, int port, std::uint64_t seed,
        std::size_t queue_limit) {
  in_addr group = {};
  if (inet_pton(AF_INET, group_text.c_str(), &group) != 1 || !IN_MULTICAST(ntohl(group.s_addr)))
    throw InputError(fmt::format("--group: '{}' is not an IPv4 multicast address", group_text));
  Impairer impairer(readRelayConfig(config_file), seed, queue_limit);
  std::vector<pollfd> fds;
  for (const auto& segment : impairer.config().segments)
    fds.push_back({openSegmentSocket(segment, group, port), POLLIN, 0});
  installStopSignals();
  installSignal(SIGHUP, onReload);
  installSignal(SIGUSR1, onReport);
  fmt::print(stderr, "grtc-impair-relay: seed {}; group {}:{}; queue limit {} per segment\n", seed, group_text, port,
             queue_limit);
  printConfig(impairer.config());

  const auto start = std::chrono::steady_clock::now();
  auto nowMs = [&] { return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count(); };
  sockaddr_in to = {};
  to.sin_family = AF_INET;
  to.sin_port = htons(static_cast<uint16_t>(port));
  to.sin_addr = group;
  std::vector<char> buffer(65536);
  while (!stopRequested()) {
    if (g_reload) {
      g_reload = 0;
      try {
        impairer.reconfigure(readRelayConfig(config_file));
        fmt::print(stderr, "grtc-impair-relay: {} re-read\n", config_file);
        printConfig(impairer.config());
      } catch (const InputError& e) {
        fmt::print(stderr, "grtc-impair-relay: {} not applied: {}\n", config_file, e.what());
      }
    }
    if (g_report) {
      g_report = 0;
      printCounts(impairer);
    }
    const double next = impairer.nextDueMs();
    int timeout = 200;  // wake up now and then for the signals' flags
    if (next >= 0) timeout = std::clamp(static_cast<int>(std::ceil(next - nowMs())), 0, 200);
    const int ready = poll(fds.data(), fds.size(), timeout);
    if (ready < 0 && errno != EINTR) throw std::runtime_error(fmt::format("poll: {}", std::strerror(errno)));
    for (std::size_t i = 0; ready > 0 && i < fds.size(); ++i) {
      if (!(fds[i].revents & POLLIN)) continue;
      // Drain what is there: one poll per datagram would fall behind a burst.
      for (int n = 0; n < 256; ++n) {
        const ssize_t got = recv(fds[i].fd, buffer.data(), buffer.size(), MSG_DONTWAIT);
        if (got < 0) break;
        impairer.arrive(static_cast<int>(i), nowMs(), buffer.data(), static_cast<std::size_t>(got));
      }
    }
    for (const Due& due : impairer.takeDue(nowMs())) {
      if (sendto(fds[due.segment].fd, due.bytes.data(), due.bytes.size(), 0, reinterpret_cast<sockaddr*>(&to),
                 sizeof to) < 0)
        impairer.counts()[due.segment].send_errors++;
    }
  }
  fmt::print(stderr, "grtc-impair-relay: stopping ({} datagrams still queued)\n", impairer.queued());
  printCounts(impairer);
  for (const auto& fd : fds) close(fd.fd);
  return kExitOk;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{
      "grtc-impair-relay: forwards the UDP multicast datagrams of one group and port between segments (one\n"
      "interface per lab host), each delivered with the delay, jitter, duplication and reordering of the\n"
      "destination's link and never between cut segments. The configuration file (re-read on SIGHUP) has\n"
      "one directive a line:\n"
      "  segment NAME DEVICE [delay_ms=D] [jitter_ms=J] [dup=P] [reorder=P] [reorder_gap_ms=G]\n"
      "  cut NAME NAME\n"
      "Jitter is a uniform draw in [-J, J] (so it reorders, as netem's does); a reordered datagram is held\n"
      "back G ms more. Every draw comes from one generator seeded by --seed (printed at start). SIGUSR1\n"
      "prints the counts per segment; SIGINT/SIGTERM print them and stop.\n"
      "Exit codes: 0 stopped by a signal, 2 bad input (flag, configuration file, interface), 3 internal error."};
  std::string config, group = "239.255.76.91";
  int port = 7667;
  std::uint64_t seed = 1;
  std::size_t queue_limit = 4096;
  app.add_option("--config", config, "the segments, their links and the cuts")->required();
  app.add_option("--group", group, "the multicast group (LCM's udpm address)")->capture_default_str();
  app.add_option("--port", port, "the UDP port")->check(CLI::Range(1, 65535))->capture_default_str();
  app.add_option("--seed", seed, "seed of every random draw")->capture_default_str();
  app.add_option("--queue-limit", queue_limit, "datagrams queued per segment at most; more are dropped (counted)")
      ->check(CLI::Range(std::size_t{1}, std::size_t{1} << 20))
      ->capture_default_str();
  return runTool("grtc-impair-relay", app, argc, argv, [&] { return run(config, group, port, seed, queue_limit); });
}
