#include "results_file.h"

#include <fcntl.h>
#include <fmt/format.h>
#include <sys/file.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <stdexcept>

#include "grtc/common/errors.h"

namespace grtc::bench {
namespace {

std::string errnoText() { return std::strerror(errno); }

// Writes all of `data` (write() may return short on signals or full pipes).
void writeAll(int fd, const std::string& data, const std::string& path) {
  size_t done = 0;
  while (done < data.size()) {
    const ssize_t n = ::write(fd, data.data() + done, data.size() - done);
    if (n < 0 && errno == EINTR) continue;
    if (n < 0) throw std::runtime_error(fmt::format("{}: write failed: {}", path, errnoText()));
    done += static_cast<size_t>(n);
  }
}

// A line is a record only if it parses and has the key fields.
bool parseRecordLine(const std::string& line, nlohmann::json& out) {
  out = nlohmann::json::parse(line, nullptr, /*allow_exceptions=*/false);
  return isRecord(out);
}

}  // namespace

std::string sceneSetOfFile(const std::string& scene_file) {
  return std::filesystem::path(scene_file).lexically_normal().parent_path().filename().string();
}

std::string sceneIdOfFile(const std::string& scene_file) {
  const std::string set = sceneSetOfFile(scene_file);
  const std::string stem = std::filesystem::path(scene_file).stem().string();
  return set.empty() ? stem : set + "/" + stem;
}

std::string sceneSetOf(const nlohmann::json& r) {
  if (r.contains("scene_set") && r.at("scene_set").is_string()) return r.at("scene_set").get<std::string>();
  if (r.contains("scene_file") && r.at("scene_file").is_string())
    return sceneSetOfFile(r.at("scene_file").get<std::string>());
  return "";
}

std::string sceneIdOf(const nlohmann::json& r) {
  const std::string set = sceneSetOf(r), scene = r.at("scene").get<std::string>();
  return set.empty() ? scene : set + "/" + scene;
}

std::string runKey(const std::string& scene_id, const std::string& approach, int run, double time_limit_s,
                   double push_time_limit_s) {
  // {} prints the shortest text that reads back as the same double, and JSON
  // round-trips doubles exactly, so keys from records and from flags agree.
  return fmt::format("{} | {} | run {} | limit {} s | push {} s", scene_id, approach, run, time_limit_s,
                     push_time_limit_s);
}

std::string runKey(const nlohmann::json& r) {
  return runKey(sceneIdOf(r), r.at("approach").get<std::string>(), r.at("run").get<int>(),
                r.at("time_limit_s").get<double>(), r.at("push_time_limit_s").get<double>());
}

bool isRecord(const nlohmann::json& j) {
  if (!j.is_object()) return false;
  auto has = [&](const char* k, auto pred) { return j.contains(k) && pred(j.at(k)); };
  auto is_string = [](const nlohmann::json& v) { return v.is_string(); };
  auto is_number = [](const nlohmann::json& v) { return v.is_number(); };
  return has("scene", is_string) && has("approach", is_string) &&
         has("run", [](const nlohmann::json& v) { return v.is_number_integer() && v.get<long long>() >= 0; }) &&
         has("success", [](const nlohmann::json& v) { return v.is_boolean(); }) &&
         has("planning_time_s", is_number) && has("time_limit_s", is_number) &&
         has("push_time_limit_s", is_number);
}

ResultsFileContents parseResults(const std::string& text) {
  ResultsFileContents c;
  size_t begin = 0;
  while (begin < text.size()) {
    const size_t nl = text.find('\n', begin);
    const bool terminated = nl != std::string::npos;
    const std::string line = text.substr(begin, terminated ? nl - begin : std::string::npos);
    const size_t next = terminated ? nl + 1 : text.size();
    nlohmann::json j;
    const bool blank = line.find_first_not_of(" \t\r") == std::string::npos;
    if (blank) {
      // nothing to count
    } else if (parseRecordLine(line, j)) {
      c.records.push_back(std::move(j));
      c.unterminated_record = !terminated;
    } else if (terminated) {
      ++c.malformed_lines;
    } else {
      c.truncated_tail = true;  // an interrupted append: not counted, cut by the appender
      c.good_size_bytes = static_cast<long long>(begin);
      return c;
    }
    begin = next;
  }
  c.good_size_bytes = static_cast<long long>(text.size());
  return c;
}

ResultsFileContents readResultsFile(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) {
    if (::access(path.c_str(), F_OK) != 0) return {};
    throw InputError(fmt::format("{}: cannot read", path));
  }
  std::ostringstream text;
  text << in.rdbuf();
  return parseResults(text.str());
}

ResultsAppender::ResultsAppender(std::string path) : path_(std::move(path)) {
  fd_ = ::open(path_.c_str(), O_RDWR | O_CREAT | O_APPEND | O_CLOEXEC, 0644);
  if (fd_ < 0) throw InputError(fmt::format("{}: cannot open for writing: {}", path_, errnoText()));
  if (::flock(fd_, LOCK_EX | LOCK_NB) != 0) {
    ::close(fd_);
    throw InputError(fmt::format("{}: in use by another grtc-bench run (locked)", path_));
  }
  existing_ = readResultsFile(path_);
  if (existing_.truncated_tail) {
    if (::ftruncate(fd_, existing_.good_size_bytes) != 0)
      throw std::runtime_error(fmt::format("{}: cannot cut the truncated last line: {}", path_, errnoText()));
  } else if (existing_.unterminated_record) {
    writeAll(fd_, "\n", path_);
  }
  for (const nlohmann::json& r : existing_.records) keys_.insert(runKey(r));
}

ResultsAppender::~ResultsAppender() {
  if (fd_ >= 0) ::close(fd_);  // releases the lock
}

void ResultsAppender::append(const nlohmann::json& record) { appendLine(record.dump()); }

void ResultsAppender::appendLine(const std::string& line) {
  nlohmann::json record;
  if (line.find('\n') != std::string::npos || !parseRecordLine(line, record))
    throw std::invalid_argument(fmt::format("{}: refusing to append a line that is not a record", path_));
  // One write() per line: O_APPEND puts it at the end in one piece.
  writeAll(fd_, line + "\n", path_);
  if (::fsync(fd_) != 0) throw std::runtime_error(fmt::format("{}: fsync failed: {}", path_, errnoText()));
  keys_.insert(runKey(record));
}

}  // namespace grtc::bench
