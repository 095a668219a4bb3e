// The harness's progress line on stderr: a redrawn bar on a terminal, one
// plain line per finished run otherwise (logs, CI), so both stay readable.
#pragma once

#include <chrono>
#include <cstdio>
#include <string>

namespace grtc::bench {

/// "42s", "3m05s", "1h02m".
std::string formatDuration(double seconds);

class HarnessProgress {
 public:
  /// `out` may be nullptr (silent). `total`: runs this invocation makes.
  HarnessProgress(std::FILE* out, int total, int jobs);

  /// A run ended: `what` names it ("scene_04 rrt run 1"), `outcome` says how
  /// ("ok 3.2 s", "failed: timeout", "not recorded").
  void finished(const std::string& what, const std::string& outcome, bool success, double wall_s,
                int running);
  /// Redraws the bar (terminals only); call now and then while runs go on.
  void tick(int running);
  /// Prints a line without garbling the bar.
  void message(const std::string& line);
  /// Ends the bar's line.
  void close();

 private:
  std::string statusLine(int running) const;
  void draw(int running);

  std::FILE* out_;
  bool tty_;
  int total_, jobs_;
  int done_ = 0, successes_ = 0;
  double run_seconds_sum_ = 0;  ///< wall time of the runs finished, for the ETA
  std::string last_;
  int last_running_ = 0;
  bool bar_shown_ = false;  ///< a bar is on the terminal's last line (redraw it after a message)
  std::chrono::steady_clock::time_point start_;
};

}  // namespace grtc::bench
