// grtc-lab-probe: measures what a lab's links do to multicast datagrams (scripts/lab.sh;
// tests/system/lab_test.sh): `send` numbers and timestamps datagrams, `receive` counts what
// arrives (lost, duplicated, reordered) and the one-way delay. The lab's hosts are
// namespaces of one machine, so both ends read the same clock.
#include <arpa/inet.h>
#include <netinet/in.h>
#include <poll.h>
#include <sys/socket.h>
#include <unistd.h>

#include <CLI/CLI.hpp>
#include <fmt/format.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstring>
#include <set>
#include <thread>
#include <vector>

#include "grtc/common/errors.h"
#include "grtc/common/tool_main.h"

namespace {

using namespace grtc;
constexpr char kMagic[4] = {'G', 'L', 'P', '1'};
constexpr std::size_t kHeader = 4 + 4 + 8;

long long nowNs() {
  return std::chrono::duration_cast<std::chrono::nanoseconds>(std::chrono::system_clock::now().time_since_epoch())
      .count();
}

in_addr groupAddress(const std::string& text) {
  in_addr group = {};
  if (inet_pton(AF_INET, text.c_str(), &group) != 1 || !IN_MULTICAST(ntohl(group.s_addr)))
    throw InputError(fmt::format("--group: '{}' is not an IPv4 multicast address", text));
  return group;
}

int openSocket() {
  const int fd = socket(AF_INET, SOCK_DGRAM | SOCK_CLOEXEC, 0);
  if (fd < 0) throw std::runtime_error(fmt::format("socket: {}", std::strerror(errno)));
  return fd;
}

int send(const std::string& group_text, int port, int count, std::size_t size, double interval_ms) {
  const in_addr group = groupAddress(group_text);
  const int fd = openSocket();
  const int ttl = 1, loop = 0;
  setsockopt(fd, IPPROTO_IP, IP_MULTICAST_TTL, &ttl, sizeof ttl);
  setsockopt(fd, IPPROTO_IP, IP_MULTICAST_LOOP, &loop, sizeof loop);
  sockaddr_in to = {};
  to.sin_family = AF_INET;
  to.sin_port = htons(static_cast<uint16_t>(port));
  to.sin_addr = group;
  std::vector<char> buf(size, 'x');
  int errors = 0;
  for (uint32_t seq = 0; seq < static_cast<uint32_t>(count); ++seq) {
    const long long t = nowNs();
    std::memcpy(buf.data(), kMagic, 4);
    std::memcpy(buf.data() + 4, &seq, 4);
    std::memcpy(buf.data() + 8, &t, 8);
    if (sendto(fd, buf.data(), buf.size(), 0, reinterpret_cast<sockaddr*>(&to), sizeof to) < 0) errors++;
    std::this_thread::sleep_for(std::chrono::duration<double, std::milli>(interval_ms));
  }
  close(fd);
  fmt::print("{{\"sent\":{},\"size\":{},\"send_errors\":{}}}\n", count, size, errors);
  return errors == 0 ? kExitOk : kExitNoSolution;
}

int receive(const std::string& group_text, int port, int expect, double timeout_s, double quiet_s) {
  const in_addr group = groupAddress(group_text);
  const int fd = openSocket();
  const int one = 1;
  setsockopt(fd, SOL_SOCKET, SO_REUSEADDR, &one, sizeof one);
  const int buf = 4 << 20;
  if (setsockopt(fd, SOL_SOCKET, SO_RCVBUFFORCE, &buf, sizeof buf) != 0)
    setsockopt(fd, SOL_SOCKET, SO_RCVBUF, &buf, sizeof buf);
  sockaddr_in addr = {};
  addr.sin_family = AF_INET;
  addr.sin_port = htons(static_cast<uint16_t>(port));
  addr.sin_addr = group;
  if (bind(fd, reinterpret_cast<sockaddr*>(&addr), sizeof addr) != 0)
    throw InputError(fmt::format("bind {}:{}: {}", group_text, port, std::strerror(errno)));
  ip_mreqn mreq = {};
  mreq.imr_multiaddr = group;
  if (setsockopt(fd, IPPROTO_IP, IP_ADD_MEMBERSHIP, &mreq, sizeof mreq) != 0)
    throw InputError(fmt::format("joining {}: {} (no multicast route?)", group_text, std::strerror(errno)));
  fmt::print(stderr, "grtc-lab-probe: listening on {}:{}\n", group_text, port);
  std::set<uint32_t> seen;
  std::vector<double> delays;
  long long duplicates = 0, reordered = 0, received = 0;
  long long max_seq = -1;
  std::vector<char> data(65536);
  const long long start = nowNs();
  long long last = start;
  while (true) {
    const long long now = nowNs();
    if (now - start > timeout_s * 1e9) break;
    if (received > 0 && now - last > quiet_s * 1e9) break;
    if (static_cast<long long>(seen.size()) >= expect && now - last > 0.2e9) break;  // late duplicates
    pollfd p{fd, POLLIN, 0};
    if (poll(&p, 1, 50) <= 0) continue;
    const ssize_t got = recv(fd, data.data(), data.size(), 0);
    if (got < static_cast<ssize_t>(kHeader) || std::memcmp(data.data(), kMagic, 4) != 0) continue;
    last = nowNs();
    received++;
    uint32_t seq = 0;
    long long sent = 0;
    std::memcpy(&seq, data.data() + 4, 4);
    std::memcpy(&sent, data.data() + 8, 8);
    if (!seen.insert(seq).second) {
      duplicates++;
      continue;
    }
    if (static_cast<long long>(seq) < max_seq) reordered++;
    max_seq = std::max<long long>(max_seq, seq);
    delays.push_back((last - sent) / 1e6);
  }
  close(fd);
  double mean = 0, sd = 0, lo = 0, hi = 0;
  if (!delays.empty()) {
    for (double d : delays) mean += d;
    mean /= static_cast<double>(delays.size());
    for (double d : delays) sd += (d - mean) * (d - mean);
    sd = delays.size() > 1 ? std::sqrt(sd / static_cast<double>(delays.size() - 1)) : 0;
    lo = *std::min_element(delays.begin(), delays.end());
    hi = *std::max_element(delays.begin(), delays.end());
  }
  fmt::print(
      "{{\"expected\":{},\"received\":{},\"unique\":{},\"lost\":{},\"duplicates\":{},\"reordered\":{},"
      "\"delay_ms\":{{\"mean\":{:.3f},\"sd\":{:.3f},\"min\":{:.3f},\"max\":{:.3f}}}}}\n",
      expect, received, seen.size(), expect - static_cast<long long>(seen.size()), duplicates, reordered, mean, sd, lo,
      hi);
  return kExitOk;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{
      "grtc-lab-probe: measures a lab link. `send` sends COUNT numbered, timestamped datagrams of SIZE bytes to\n"
      "the group; `receive` counts them and prints one JSON line: received, unique, lost, duplicates,\n"
      "reordered (arrived after a later one) and the one-way delay (mean, sd, min, max in ms; both ends on\n"
      "one machine's clock). Exit codes: 0 done, 1 send errors, 2 bad input, 3 internal error."};
  app.require_subcommand(1);
  std::string group = "239.255.76.91";
  int port = 7692, count = 500, expect = 500;
  std::size_t size = 200;
  double interval_ms = 2, timeout_s = 30, quiet_s = 2;
  auto* tx = app.add_subcommand("send", "send numbered datagrams");
  auto* rx = app.add_subcommand("receive", "count them");
  for (auto* sub : {tx, rx}) {
    sub->add_option("--group", group, "multicast group")->capture_default_str();
    sub->add_option("--port", port, "UDP port")->check(CLI::Range(1, 65535))->capture_default_str();
  }
  tx->add_option("--count", count, "datagrams")->check(CLI::Range(1, 1000000))->capture_default_str();
  tx->add_option("--size", size, "bytes each (over 1472: IP fragments)")
      ->check(CLI::Range(std::size_t{16}, std::size_t{65000}))
      ->capture_default_str();
  tx->add_option("--interval-ms", interval_ms, "pause between datagrams")->check(CLI::Range(0.0, 1000.0))->capture_default_str();
  rx->add_option("--expect", expect, "datagrams sent")->check(CLI::Range(1, 1000000))->capture_default_str();
  rx->add_option("--timeout", timeout_s, "give up after this long, s")->check(CLI::Range(0.1, 600.0))->capture_default_str();
  rx->add_option("--quiet", quiet_s, "stop after this long without a datagram, s")->check(CLI::Range(0.1, 60.0))->capture_default_str();
  return runTool("grtc-lab-probe", app, argc, argv, [&] {
    return tx->parsed() ? send(group, port, count, size, interval_ms) : receive(group, port, expect, timeout_s, quiet_s);
  });
}
