// `grtc-bench report`: the Markdown tables and the figure from a results
// directory (options only; harness_report.h holds the logic).
#include <fmt/format.h>

#include <memory>

#include "commands.h"
#include "harness_report.h"

namespace grtc::bench {

void addReportCommand(CLI::App& app) {
  struct Options {
    std::string results_dir;
    std::string out_prefix;
  };
  auto opt = std::make_shared<Options>();
  CLI::App* cmd = app.add_subcommand(
      "report", "tables (like the paper's Table I) and figure (like its Fig. 5) from a `run` results directory");
  cmd->footer("Writes PREFIX report.md, figure.svg and figure.png and prints the Markdown; RESULTS_DIR/ompl/*.log:\n"
              "the runs in OMPL's benchmark log format (ompl_benchmark_statistics, Planner Arena).\n"
              "Exit codes: 0 ok, 2 no results file or no records in it.");
  cmd->add_option("RESULTS_DIR", opt->results_dir, "directory holding results.jsonl")->required();
  cmd->add_option("--out-prefix", opt->out_prefix,
                  "prefix of the output files, e.g. docs/quick_ (default: RESULTS_DIR/)");
  cmd->callback([opt] {
    const ReportFiles files = writeReport(opt->results_dir, opt->out_prefix);
    if (files.report.malformed_lines > 0 || files.report.duplicates > 0)
      fmt::print(stderr, "grtc-bench report: warning: skipped {} malformed lines and {} duplicate records\n",
                 files.report.malformed_lines, files.report.duplicates);
    fmt::print("{}", files.markdown);
    fmt::print(stderr, "grtc-bench report: wrote {}, {}, {} and {} OMPL benchmark logs in {}/ompl\n",
               files.markdown_path, files.svg_path, files.png_path, files.ompl_logs.size(), opt->results_dir);
  });
}

}  // namespace grtc::bench
