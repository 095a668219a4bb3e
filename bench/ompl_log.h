// Our runs in OMPL's benchmark log format (the one ompl::tools::Benchmark
// writes; `ompl_benchmark_statistics` from Debian's ompl-demos turns it into
// the SQLite database Planner Arena reads), so OMPL users can load GRTC's
// results with their usual tools.
//
// One experiment per scene ("bench_real/scene_01"), one planner per approach,
// one run per record of results.jsonl. Run properties: time (planning time,
// s), solved, wall_time, proposed and successful actions, guidance time,
// propagations, run index; a value the record does not have is left empty
// (NULL in the database).
#pragma once

#include <string>
#include <vector>

#include <nlohmann/json.hpp>

namespace grtc::bench {

/// The log text of one experiment: `records` are of one scene (any order;
/// grouped by approach in approach order, runs by index).
std::string omplLogText(const std::string& experiment, const std::vector<nlohmann::json>& records,
                        const std::string& host, const std::string& date);

/// Writes DIR/ompl/<set>_<scene>.log for every scene of `records`; returns
/// the paths. Throws InputError when a file cannot be written.
std::vector<std::string> writeOmplLogs(const std::string& results_dir, const std::vector<nlohmann::json>& records);

}  // namespace grtc::bench
