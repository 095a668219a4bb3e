// results.jsonl: the experiment harness's one file of truth.
//
// One JSON object per line, one line per finished run (docs/experiments.md).
// Lines are only ever appended, each with a single write() followed by
// fsync(), so a crash or Ctrl-C can at worst leave a truncated last line;
// readers ignore it and the appender cuts it off before writing. Two runs
// are the same run when their keys (scene set and scene, approach, run index,
// time limits) are equal: that is what resuming skips.
#pragma once

#include <set>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

namespace grtc::bench {

/// Bumped when a field changes meaning; a new field alone does not bump it.
inline constexpr int kHarnessVersion = 1;

/// The scene set of a scene file: the name of the directory holding it
/// ("bench" for scenes/bench/scene_01.xml).
std::string sceneSetOfFile(const std::string& scene_file);
/// A scene's id in an experiment: "SET/STEM" ("bench_real/scene_01"), unique
/// when several scene sets run together.
std::string sceneIdOfFile(const std::string& scene_file);

/// The scene set of a record: its `scene_set` field; for records written
/// before that field existed, the directory of its `scene_file`; "" when it
/// has neither (hand-written records).
std::string sceneSetOf(const nlohmann::json& record);
/// The scene id of a record: "SET/SCENE", or `scene` alone when the set is "".
std::string sceneIdOf(const nlohmann::json& record);

/// The identity of a run, as a printable string; `scene_id` as sceneIdOf gives it.
std::string runKey(const std::string& scene_id, const std::string& approach, int run, double time_limit_s,
                   double push_time_limit_s);
/// Same, from a record (which must satisfy isRecord).
std::string runKey(const nlohmann::json& record);

/// True when `j` is an object with the fields every reader relies on, of the
/// right types: scene, approach (strings), run (integer >= 0), success (bool),
/// planning_time_s, time_limit_s, push_time_limit_s (numbers).
bool isRecord(const nlohmann::json& j);

struct ResultsFileContents {
  std::vector<nlohmann::json> records;  ///< complete lines that are records, in file order
  int malformed_lines = 0;              ///< complete lines that are not (blank lines excluded)
  bool truncated_tail = false;          ///< the last line has no '\n' and is not a record
  bool unterminated_record = false;     ///< the last line is a record but lacks its '\n'
  long long good_size_bytes = 0;        ///< file length without a truncated tail
};

/// Parses `text` as results.jsonl.
ResultsFileContents parseResults(const std::string& text);
/// Reads and parses a file; a missing file reads as empty. Throws InputError
/// if it exists but cannot be read.
ResultsFileContents readResultsFile(const std::string& path);

/// The writer of one results file. Holds an exclusive lock on it (a second
/// harness on the same directory is refused), repairs the tail (cuts a
/// truncated last line, terminates an unterminated record) and appends.
class ResultsAppender {
 public:
  /// Creates the file if needed. Throws InputError if it cannot be opened or
  /// another process holds the lock.
  explicit ResultsAppender(std::string path);
  ~ResultsAppender();
  ResultsAppender(const ResultsAppender&) = delete;
  ResultsAppender& operator=(const ResultsAppender&) = delete;

  /// What the file held when it was opened (after the repair).
  const ResultsFileContents& existing() const { return existing_; }
  /// Keys of the records already in the file, including appended ones.
  const std::set<std::string>& keys() const { return keys_; }

  /// Appends one record as a line and syncs it to disk. Throws
  /// std::runtime_error on I/O failure.
  void append(const nlohmann::json& record);
  /// Same for a line already serialised (kept verbatim, field order
  /// included); throws std::invalid_argument if it is not a record.
  void appendLine(const std::string& line);

 private:
  std::string path_;
  int fd_ = -1;
  ResultsFileContents existing_;
  std::set<std::string> keys_;
};

}  // namespace grtc::bench
