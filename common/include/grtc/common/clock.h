// Time as the nodes see it: injected, so timeouts, watchdogs, resends and
// budgets can be tested on a fake clock in microseconds of real time.
//
// Every process library (coordinator, worker, state server, bridge, console,
// bus) reads time through a Clock; the real one is the only place that reads
// the system clocks (tests/architecture/check_rules.sh enforces it).
#pragma once

#include <atomic>
#include <chrono>
#include <cstdint>

namespace grtc {

class Clock {
 public:
  using time_point = std::chrono::steady_clock::time_point;
  using duration = std::chrono::steady_clock::duration;

  virtual ~Clock() = default;
  /// Monotonic time, for timeouts, rates and budgets.
  virtual time_point now() const = 0;
  /// Microseconds since the Unix epoch, for message stamps and log names.
  virtual int64_t wallUtime() const = 0;
};

/// The machine's clocks (steady and system).
class SystemClock final : public Clock {
 public:
  time_point now() const override { return std::chrono::steady_clock::now(); }
  int64_t wallUtime() const override {
    return std::chrono::duration_cast<std::chrono::microseconds>(
               std::chrono::system_clock::now().time_since_epoch())
        .count();
  }
};

/// The process's real clock (one instance; nodes default to it).
inline const Clock& systemClock() {
  static const SystemClock clock;
  return clock;
}

/// A clock that moves only when told (tests). Thread-safe: a node's threads
/// may read it while the test advances it.
class FakeClock final : public Clock {
 public:
  /// Starts at steady time `start` (not zero: "never" is often zero) and wall
  /// time 2026-01-01 00:00 UTC.
  explicit FakeClock(duration start = std::chrono::seconds(1000), int64_t wall_start_utime = 1767225600000000)
      : ticks_(start.count()), wall_offset_us_(wall_start_utime - toMicros(start)) {}

  time_point now() const override { return time_point(duration(ticks_.load())); }
  int64_t wallUtime() const override { return wall_offset_us_ + toMicros(duration(ticks_.load())); }

  void advance(duration d) { ticks_.fetch_add(d.count()); }
  void advanceSeconds(double s) {
    advance(std::chrono::duration_cast<duration>(std::chrono::duration<double>(s)));
  }

 private:
  static int64_t toMicros(duration d) { return std::chrono::duration_cast<std::chrono::microseconds>(d).count(); }
  std::atomic<duration::rep> ticks_;
  int64_t wall_offset_us_;
};

/// Seconds from `from` to `to` (negative if `to` is earlier).
inline double secondsBetween(Clock::time_point from, Clock::time_point to) {
  return std::chrono::duration<double>(to - from).count();
}
inline double secondsSince(const Clock& clock, Clock::time_point t) { return secondsBetween(t, clock.now()); }

/// `t` plus `s` seconds.
inline Clock::time_point after(Clock::time_point t, double s) {
  return t + std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(s));
}

}  // namespace grtc
