// `grtc-bench report`: the paper's Table I and Fig. 5 from a results.jsonl.
//
// Statistics, stated once here and in the report itself:
// - planning time, "all runs": a failed run counts at its time limit (the
//   paper's Fig. 5: an unfinished run cost the whole budget);
// - planning time, "successful runs": failures left out;
// - both as mean with the half-width of a 95 % confidence interval from
//   Student's t with n - 1 degrees of freedom: t * sd / sqrt(n);
// - actions and guidance time (Table I): mean and sample sd (n - 1) over every
//   run that records the field, successful or not.
#pragma once

#include <limits>
#include <string>
#include <vector>

#include "results_file.h"

namespace grtc::bench {

/// The two-sided 95 % quantile of Student's t (t_{0.975}) for `dof` >= 1
/// degrees of freedom: tabulated to 30, an expansion in 1/dof beyond.
double studentT975(int dof);

struct SampleStats {
  int n = 0;
  double mean = std::numeric_limits<double>::quiet_NaN();
  double sd = std::numeric_limits<double>::quiet_NaN();    ///< sample sd (n - 1); NaN for n < 2
  double ci95 = std::numeric_limits<double>::quiet_NaN();  ///< CI half-width; NaN for n < 2
};
SampleStats sampleStats(const std::vector<double>& values);

/// One approach, over all scenes or on one scene.
struct GroupStats {
  int runs = 0;
  int successes = 0;
  SampleStats time_all;         ///< planning_time_s, failures at time_limit_s
  SampleStats time_successful;  ///< planning_time_s of successful runs
  SampleStats guidance_all;     ///< guidance_time_s, absent counted as 0 (the figure's light shade)
  SampleStats proposed_actions, successful_actions, guidance_time;  ///< runs that record them
  double time_limit_s = 0;      ///< the largest among the runs
  double successPercent() const { return runs > 0 ? 100.0 * successes / runs : 0.0; }
};

struct Report {
  std::string results_path;
  int records = 0;          ///< distinct runs used
  int malformed_lines = 0;  ///< skipped: not a record (a truncated last line included)
  int duplicates = 0;       ///< skipped: a second record of a run already read
  std::vector<std::string> approaches;  ///< labels, in the order first seen
  std::vector<std::string> scenes;      ///< scene ids ("bench_real/scene_01", sceneIdOf), sorted
  std::vector<std::string> scene_sets;  ///< distinct sets of `scenes`, sorted ("" for records without one)
  std::vector<int> scene_set_of;        ///< [scene]: index into scene_sets
  std::vector<GroupStats> overall;      ///< [approach]
  std::vector<std::vector<GroupStats>> per_set;    ///< [scene set][approach]; runs == 0 if none
  std::vector<std::vector<GroupStats>> per_scene;  ///< [scene][approach]; runs == 0 if none
  std::vector<std::string> hosts;
  std::vector<double> time_limits_s, push_time_limits_s;  ///< distinct, sorted
  long long first_utime = 0, last_utime = 0;
};

/// The label of a record's approach: its name, plus its limits when the file
/// mixes several (so different budgets are never averaged together).
Report buildReport(const ResultsFileContents& contents, const std::string& results_path);

/// The Markdown report; `figure_png` is linked if non-empty.
std::string reportMarkdown(const Report& report, const std::string& figure_png);

struct ReportFiles {
  std::string markdown_path, svg_path, png_path;
  std::vector<std::string> ompl_logs;  ///< RESULTS_DIR/ompl/*.log (ompl_log.h)
  std::string markdown;
  Report report;
};

/// Reads RESULTS_DIR/results.jsonl and writes <prefix>report.md,
/// <prefix>figure.svg and <prefix>figure.png; prefix "" means "RESULTS_DIR/".
/// Throws InputError if the file is missing or holds no record.
ReportFiles writeReport(const std::string& results_dir, const std::string& out_prefix);

}  // namespace grtc::bench
