// The experiment harness: every (scene, approach, run) of an experiment, on
// one or more scene sets (directories; scene ids "SET/STEM"),
// each in its own child process, recorded one JSON line at a time in
// RESULTS_DIR/results.jsonl (docs/experiments.md).
//
// Resumable by construction: runs already in the file are skipped, so an
// interrupted experiment is continued by repeating its command. Runs are
// ordered run index first (all scenes and approaches with run 0, then run 1,
// ...), so a stopped experiment has balanced partial results.
#pragma once

#include <cstdio>
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "approaches.h"

namespace grtc::bench {

/// The scene sets an experiment runs unless told otherwise, relative to the
/// source tree: the bundled benchmark and its realistic twin, side by side.
inline const std::vector<std::string> kDefaultSceneSets = {"scenes/bench", "scenes/bench_real"};

/// Named sets of defaults for the experiment's size.
struct Profile {
  int runs = 3;
  double time_limit_s = 60;
  double push_time_limit_s = 10;
  std::vector<std::string> scene_sets = kDefaultSceneSets;  ///< relative to the source tree
};
/// "quick" (3 runs, 60 s, push 10 s) or "paper" (10 runs, 300 s, push 10 s,
/// the paper's T_overall and T_pushing), both on kDefaultSceneSets;
/// InputError otherwise.
Profile findProfile(const std::string& name);

/// One directory of scenes. Its name (the directory's own name) prefixes its
/// scenes' ids in the results: "bench_real/scene_01".
struct SceneSet {
  std::string name;
  std::string dir;
  std::vector<std::string> files;  ///< every *.xml in dir, sorted
};

/// Splits the --scenes value "DIR[,DIR...]"; InputError for an empty entry
/// or a directory given twice.
std::vector<std::string> parseSceneDirList(const std::string& list);

/// The sets of `dirs`, in the given order; InputError (naming --scenes) if a
/// directory is missing or has no scene, or two have the same name.
std::vector<SceneSet> listSceneSets(const std::vector<std::string>& dirs);

struct HarnessOptions {
  /// Scene sets: every *.xml of each directory, sorted by name, sets in this order.
  std::vector<std::string> scene_dirs;
  std::vector<std::string> approaches;   ///< registered names (approaches.h)
  int runs = 3;
  double time_limit_s = 60;              ///< T_overall, wall-clock seconds
  double push_time_limit_s = 10;         ///< T_pushing
  int jobs = 1;                          ///< runs at once, each in a child process
  std::string out_dir;
  unsigned seed = 1;                     ///< run r uses seed + r
  std::string profile;                   ///< recorded in run.json only
  std::vector<std::string> command_line; ///< recorded in run.json only
  /// The binary whose `run-one` subcommand makes one run. Tests point it at
  /// grtc-bench; the tool itself re-executes itself.
  std::string worker_exe = "/proc/self/exe";
  std::FILE* progress = stderr;          ///< progress and warnings; nullptr: silent
};

/// Sorted *.xml files of `dir`; InputError if it is missing or has none.
std::vector<std::string> listScenes(const std::string& dir);

/// Checks every option, loads every scene and runs each approach's own check;
/// throws InputError with a one-line message naming the flag or file.
void validate(const HarnessOptions& options);

struct HarnessSummary {
  int total = 0;             ///< runs in the experiment
  int already_recorded = 0;  ///< skipped: in results.jsonl before this call
  int recorded = 0;          ///< finished and appended by this call
  int successes = 0;         ///< of those recorded by this call
  int unrecorded = 0;        ///< children that crashed, timed out or printed garbage
};

/// Runs what is missing from RESULTS_DIR/results.jsonl, appending each record
/// as its run ends; writes RESULTS_DIR/run.json. Throws InputError for bad
/// options (before any run starts).
HarnessSummary runHarness(const HarnessOptions& options);

/// The record of one run: the harness's common fields plus the outcome
/// (field order as documented in docs/experiments.md).
nlohmann::ordered_json makeRecord(const RunSpec& spec, const RunOutcome& outcome, double wall_s);

/// Makes one run in this process: looks the approach up, runs it, returns its record.
nlohmann::ordered_json runOne(const RunSpec& spec);

/// The `run-one` subcommand: runOne, then the record as one line on stdout.
/// While the approach runs, stdout is pointed at stderr, so whatever a
/// library prints cannot corrupt the line the parent reads.
void runOneToStdout(const RunSpec& spec);

/// The `run-one` command line that makes `spec` in a child.
std::vector<std::string> runOneArgv(const std::string& exe, const RunSpec& spec);

/// This process's argv (for run.json), from /proc/self/cmdline.
std::vector<std::string> processCommandLine();

/// How long a child may take before it is killed: its budget plus a margin
/// for loading, verification and a machine under load.
double childDeadline(const RunSpec& spec);

/// This machine's host name ("unknown" when it cannot be read), as records and OMPL logs give it.
std::string hostName();

}  // namespace grtc::bench
