#include "harness_progress.h"

#include <fmt/format.h>
#include <sys/ioctl.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>

namespace grtc::bench {
namespace {

int terminalColumns(std::FILE* out) {
  winsize ws{};
  if (::ioctl(fileno(out), TIOCGWINSZ, &ws) == 0 && ws.ws_col > 20) return ws.ws_col;
  return 100;
}

}  // namespace

std::string formatDuration(double seconds) {
  const long long s = std::llround(std::max(0.0, seconds));
  if (s < 60) return fmt::format("{}s", s);
  if (s < 3600) return fmt::format("{}m{:02}s", s / 60, s % 60);
  return fmt::format("{}h{:02}m", s / 3600, (s % 3600) / 60);
}

HarnessProgress::HarnessProgress(std::FILE* out, int total, int jobs)
    : out_(out),
      tty_(out != nullptr && ::isatty(fileno(out))),
      total_(total),
      jobs_(std::max(1, jobs)),
      start_(std::chrono::steady_clock::now()) {}

std::string HarnessProgress::statusLine(int running) const {
  const double elapsed = std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count();
  // ETA: the mean run time so far, spread over the jobs still useful.
  const int remaining = total_ - done_;
  const std::string eta =
      remaining <= 0 ? formatDuration(0)
      : done_ > 0    ? formatDuration(run_seconds_sum_ / done_ * remaining / std::min(jobs_, remaining))
                     : std::string("?");
  return fmt::format("{}/{} done, {} ok, {} running, {} elapsed, ETA {}{}", done_, total_, successes_, running,
                     formatDuration(elapsed), eta, last_.empty() ? "" : " | last: " + last_);
}

void HarnessProgress::draw(int running) {
  last_running_ = running;
  if (!out_ || !tty_) return;
  constexpr int kBarWidth = 20;
  const int filled = total_ > 0 ? kBarWidth * done_ / total_ : kBarWidth;
  std::string line = fmt::format("[{}{}] {}", std::string(filled, '#'), std::string(kBarWidth - filled, '.'),
                                 statusLine(running));
  const size_t width = static_cast<size_t>(terminalColumns(out_) - 1);
  if (line.size() > width) line.resize(width);
  fmt::print(out_, "\r{}\x1b[K", line);
  std::fflush(out_);
  bar_shown_ = true;
}

void HarnessProgress::finished(const std::string& what, const std::string& outcome, bool success,
                               double wall_s, int running) {
  ++done_;
  if (success) ++successes_;
  run_seconds_sum_ += wall_s;
  last_ = fmt::format("{}: {}", what, outcome);
  if (!out_) return;
  if (tty_) draw(running);
  else fmt::print(out_, "{}\n", statusLine(running));
}

void HarnessProgress::tick(int running) {
  if (tty_) draw(running);
}

void HarnessProgress::message(const std::string& line) {
  if (!out_) return;
  if (bar_shown_) fmt::print(out_, "\r\x1b[K");
  fmt::print(out_, "{}\n", line);
  if (bar_shown_) draw(last_running_);
  std::fflush(out_);
}

void HarnessProgress::close() {
  if (out_ && bar_shown_) fmt::print(out_, "\n");
  bar_shown_ = false;
}

}  // namespace grtc::bench
