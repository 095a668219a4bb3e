#include "grtc/impair/impairer.h"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <fstream>
#include <sstream>

#include "grtc/common/errors.h"

namespace grtc::impair {
namespace {

double number(const std::string& where, const std::string& key, const std::string& value, double lo, double hi) {
  std::size_t used = 0;
  double v = 0;
  try {
    v = std::stod(value, &used);
  } catch (const std::exception&) {
    used = 0;
  }
  if (used != value.size() || !std::isfinite(v))
    throw InputError(fmt::format("{}: {}: '{}' is not a number", where, key, value));
  if (v < lo || v > hi) throw InputError(fmt::format("{}: {} must be in [{}, {}], got {}", where, key, lo, hi, v));
  return v;
}

void setOption(LinkImpairment& link, const std::string& where, const std::string& option) {
  const auto eq = option.find('=');
  if (eq == std::string::npos) throw InputError(fmt::format("{}: '{}' is not KEY=VALUE", where, option));
  const std::string key = option.substr(0, eq), value = option.substr(eq + 1);
  // Bounds keep queues finite: at most a minute of delay.
  if (key == "delay_ms") link.delay_ms = number(where, key, value, 0, 60000);
  else if (key == "jitter_ms") link.jitter_ms = number(where, key, value, 0, 60000);
  else if (key == "dup") link.dup = number(where, key, value, 0, 1);
  else if (key == "reorder") link.reorder = number(where, key, value, 0, 1);
  else if (key == "reorder_gap_ms") link.reorder_gap_ms = number(where, key, value, 0, 60000);
  else throw InputError(fmt::format("{}: unknown impairment '{}' (delay_ms, jitter_ms, dup, reorder, reorder_gap_ms)", where, key));
}

}  // namespace

RelayConfig parseRelayConfig(const std::string& text, const std::string& file) {
  RelayConfig config;
  std::istringstream in(text);
  std::string line;
  std::vector<std::pair<std::string, std::string>> cuts;
  for (int n = 1; std::getline(in, line); ++n) {
    if (const auto hash = line.find('#'); hash != std::string::npos) line.resize(hash);
    std::istringstream words(line);
    std::vector<std::string> w;
    for (std::string s; words >> s;) w.push_back(s);
    if (w.empty()) continue;
    const std::string where = fmt::format("{}:{}", file, n);
    if (w[0] == "segment") {
      if (w.size() < 3) throw InputError(where + ": segment NAME DEVICE [KEY=VALUE...]");
      for (const auto& s : config.segments)
        if (s.name == w[1]) throw InputError(fmt::format("{}: segment '{}' given twice", where, w[1]));
      Segment segment{w[1], w[2], {}};
      for (std::size_t i = 3; i < w.size(); ++i) setOption(segment.link, where, w[i]);
      config.segments.push_back(segment);
    } else if (w[0] == "cut") {
      if (w.size() != 3) throw InputError(where + ": cut NAME NAME");
      cuts.emplace_back(w[1], w[2]);
    } else {
      throw InputError(fmt::format("{}: unknown directive '{}' (segment, cut)", where, w[0]));
    }
  }
  if (config.segments.size() < 2) throw InputError(file + ": at least two segments are needed");
  auto index = [&](const std::string& name) {
    for (std::size_t i = 0; i < config.segments.size(); ++i)
      if (config.segments[i].name == name) return static_cast<int>(i);
    throw InputError(fmt::format("{}: cut names an unknown segment '{}'", file, name));
  };
  for (const auto& [a, b] : cuts) {
    const int i = index(a), j = index(b);
    if (i == j) throw InputError(fmt::format("{}: cut {} {}: a segment cannot be cut from itself", file, a, b));
    config.cuts.insert({std::min(i, j), std::max(i, j)});
  }
  return config;
}

RelayConfig readRelayConfig(const std::string& file) {
  std::ifstream in(file);
  if (!in) throw InputError(file + ": cannot open");
  std::stringstream text;
  text << in.rdbuf();
  return parseRelayConfig(text.str(), file);
}

Impairer::Impairer(RelayConfig config, std::uint64_t seed, std::size_t queue_limit)
    : config_(std::move(config)),
      rng_(seed),
      queue_limit_(queue_limit),
      counts_(config_.segments.size()),
      queued_per_segment_(config_.segments.size(), 0) {}

void Impairer::reconfigure(RelayConfig config) {
  if (config.segments.size() != config_.segments.size())
    throw InputError("the segments cannot change while the relay runs");
  for (std::size_t i = 0; i < config.segments.size(); ++i)
    if (config.segments[i].name != config_.segments[i].name || config.segments[i].device != config_.segments[i].device)
      throw InputError(fmt::format("segment {} changed ('{}' on {}): the segments cannot change while the relay runs",
                                   i + 1, config.segments[i].name, config.segments[i].device));
  config_ = std::move(config);
}

void Impairer::arrive(int from, double now_ms, const char* data, std::size_t size) {
  counts_[from].received++;
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  for (int to = 0; to < static_cast<int>(config_.segments.size()); ++to) {
    if (to == from) continue;
    if (config_.cut(from, to)) {
      counts_[to].cut++;
      continue;
    }
    const LinkImpairment& link = config_.segments[to].link;
    // Draws happen in a fixed order whatever the parameters, so a seed replays exactly.
    const int copies = unit(rng_) < link.dup ? 2 : 1;
    if (copies == 2) counts_[to].duplicated++;
    for (int c = 0; c < copies; ++c) {
      const double jitter = (2 * unit(rng_) - 1) * link.jitter_ms;
      const bool hold = unit(rng_) < link.reorder;
      double delay = std::max(0.0, link.delay_ms + jitter);
      if (hold) {
        delay += link.reorder_gap_ms;
        counts_[to].reordered++;
      }
      schedule(to, now_ms + delay, data, size);
    }
  }
}

void Impairer::schedule(int to, double at_ms, const char* data, std::size_t size) {
  if (queued_per_segment_[to] >= queue_limit_) {
    counts_[to].overflow++;
    return;
  }
  Due due{at_ms, order_++, to, std::vector<char>(data, data + size)};
  queue_.emplace(std::make_pair(at_ms, due.order), std::move(due));
  queued_per_segment_[to]++;
  queued_++;
}

std::vector<Due> Impairer::takeDue(double now_ms) {
  std::vector<Due> out;
  while (!queue_.empty() && queue_.begin()->first.first <= now_ms) {
    Due due = std::move(queue_.begin()->second);
    queue_.erase(queue_.begin());
    queued_per_segment_[due.segment]--;
    queued_--;
    counts_[due.segment].forwarded++;
    out.push_back(std::move(due));
  }
  return out;
}

double Impairer::nextDueMs() const { return queue_.empty() ? -1.0 : queue_.begin()->first.first; }

}  // namespace grtc::impair
