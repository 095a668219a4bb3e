// The impairing relay's model (grtc-impair-relay; docs/distributed.md, "A lab on one
// machine"): segments (one per lab host), each with the impairments of its link, and the
// decision, per datagram and destination, of when (and how many times) it is delivered.
// No sockets and no clock here: the caller passes the time, so tests replay it exactly.
#pragma once

#include <cstdint>
#include <deque>
#include <map>
#include <random>
#include <set>
#include <string>
#include <utility>
#include <vector>

namespace grtc::impair {

/// A host's link as the relay applies it to what it delivers to that host.
struct LinkImpairment {
  double delay_ms = 0;    ///< every datagram waits this long
  double jitter_ms = 0;   ///< plus a uniform draw in [-jitter, +jitter] (at least 0 in all)
  double dup = 0;         ///< probability of a second copy (with its own delay draw)
  double reorder = 0;     ///< probability of being held back reorder_gap_ms more
  double reorder_gap_ms = 10;
  bool operator==(const LinkImpairment&) const = default;
};

struct Segment {
  std::string name;    ///< the host ("sim", "worker-1", ...)
  std::string device;  ///< the relay's interface on that host's segment
  LinkImpairment link;
};

/// The relay's configuration file, one directive a line ('#' starts a comment):
///   segment NAME DEVICE [delay_ms=D] [jitter_ms=J] [dup=P] [reorder=P] [reorder_gap_ms=G]
///   cut NAME NAME        no datagram between the two segments, either way
struct RelayConfig {
  std::vector<Segment> segments;
  std::set<std::pair<int, int>> cuts;  ///< segment indices, smaller first
  bool cut(int a, int b) const { return cuts.count(a < b ? std::make_pair(a, b) : std::make_pair(b, a)) > 0; }
};

/// Parses a configuration; throws InputError "FILE:LINE: ..." naming what is wrong.
RelayConfig parseRelayConfig(const std::string& text, const std::string& file);
RelayConfig readRelayConfig(const std::string& file);

/// Counts per destination segment (what was delivered to that host).
struct SegmentCounts {
  long long received = 0;    ///< datagrams from this segment
  long long forwarded = 0;   ///< datagrams sent to this segment
  long long duplicated = 0;  ///< extra copies scheduled
  long long reordered = 0;   ///< held back by the reorder gap
  long long cut = 0;         ///< not forwarded to this segment: cut from the sender's
  long long overflow = 0;    ///< dropped: this segment's queue was full
  long long send_errors = 0;
};

/// One datagram due for one segment.
struct Due {
  double at_ms = 0;
  long long order = 0;  ///< arrival order: equal times leave in arrival order
  int segment = 0;
  std::vector<char> bytes;
};

/// Schedules datagrams per destination with that destination's impairments, drawing from one
/// seeded generator (same seed and same arrivals: same schedule). Queues are bounded.
class Impairer {
 public:
  Impairer(RelayConfig config, std::uint64_t seed, std::size_t queue_limit);

  /// Replaces impairments and cuts; the segments (names, devices) must stay the same.
  void reconfigure(RelayConfig config);
  const RelayConfig& config() const { return config_; }

  /// A datagram arrived from segment `from` at `now_ms`: schedules its copies.
  void arrive(int from, double now_ms, const char* data, std::size_t size);
  /// Removes and returns everything due at `now_ms` or earlier, earliest first.
  std::vector<Due> takeDue(double now_ms);
  /// When the next datagram is due (or a negative number when nothing is queued).
  double nextDueMs() const;

  std::vector<SegmentCounts>& counts() { return counts_; }
  std::size_t queued() const { return queued_; }

 private:
  void schedule(int to, double at_ms, const char* data, std::size_t size);

  RelayConfig config_;
  std::mt19937_64 rng_;
  std::size_t queue_limit_;
  std::vector<SegmentCounts> counts_;
  std::multimap<std::pair<double, long long>, Due> queue_;  // (due time, order)
  std::vector<std::size_t> queued_per_segment_;
  std::size_t queued_ = 0;
  long long order_ = 0;
};

}  // namespace grtc::impair
