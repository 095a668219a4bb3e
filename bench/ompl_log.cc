#include "ompl_log.h"

#include <fmt/format.h>

#include <algorithm>
#include <ctime>
#include <filesystem>
#include <fstream>
#include <map>

#include "approaches.h"
#include "harness_run.h"
#include "grtc/common/errors.h"
#include "results_file.h"

namespace grtc::bench {
namespace fs = std::filesystem;

namespace {

struct Property {
  const char* name;  ///< a column of the runs table: no spaces
  const char* type;  ///< REAL, INTEGER or BOOLEAN
  const char* field; ///< the record's field
};
constexpr Property kProperties[] = {
    {"time", "REAL", "planning_time_s"},
    {"solved", "BOOLEAN", "success"},
    {"wall_time", "REAL", "wall_time_s"},
    {"proposed_actions", "INTEGER", "proposed_actions"},
    {"successful_actions", "INTEGER", "successful_actions"},
    {"guidance_time", "REAL", "guidance_time_s"},
    {"propagations", "INTEGER", "propagations"},
    {"run", "INTEGER", "run"},
};

// A value as the log's "; "-separated run line wants it: empty for none.
std::string cell(const nlohmann::json& record, const char* field) {
  if (!record.contains(field)) return "";
  const nlohmann::json& v = record[field];
  if (v.is_boolean()) return v.get<bool>() ? "1" : "0";
  if (v.is_number_integer()) return std::to_string(v.get<long long>());
  if (v.is_number()) return fmt::format("{}", v.get<double>());
  return "";
}

double number(const nlohmann::json& record, const char* field, double fallback) {
  return record.contains(field) && record[field].is_number() ? record[field].get<double>() : fallback;
}

// Names in the log are single tokens (the reader splits on whitespace).
std::string token(std::string s) {
  std::replace_if(s.begin(), s.end(), [](unsigned char c) { return std::isspace(c) != 0; }, '_');
  return s.empty() ? "unnamed" : s;
}

std::string utcNow() {
  const std::time_t now = std::time(nullptr);
  std::tm utc{};
  gmtime_r(&now, &utc);
  char when[40];
  std::strftime(when, sizeof when, "%Y-%m-%d %H:%M:%S UTC", &utc);
  return when;
}

}  // namespace

std::string omplLogText(const std::string& experiment, const std::vector<nlohmann::json>& records,
                        const std::string& host, const std::string& date) {
  std::map<std::string, std::vector<const nlohmann::json*>> by_approach;
  double total_s = 0, time_limit_s = 0, push_limit_s = 0;
  long long seed = 0;
  for (const nlohmann::json& r : records) {
    by_approach[r.value("approach", std::string("unknown"))].push_back(&r);
    total_s += number(r, "wall_time_s", number(r, "planning_time_s", 0));
    time_limit_s = std::max(time_limit_s, number(r, "time_limit_s", 0));
    push_limit_s = std::max(push_limit_s, number(r, "push_time_limit_s", 0));
    if (r.contains("seed") && r["seed"].is_number_integer()) seed = r["seed"].get<long long>();
  }
  std::vector<std::string> approaches;
  for (const auto& [name, runs] : by_approach) approaches.push_back(name);
  std::sort(approaches.begin(), approaches.end(), [](const std::string& a, const std::string& b) {
    return approachRank(a) != approachRank(b) ? approachRank(a) < approachRank(b) : a < b;
  });
  size_t runs_per_planner = 0;
  for (const auto& [name, runs] : by_approach) runs_per_planner = std::max(runs_per_planner, runs.size());

  std::string out;
  out += "GRTC version 1\n";
  out += fmt::format("Experiment {}\n", token(experiment));
  out += "0 experiment properties\n";
  out += fmt::format("Running on {}\n", token(host));
  out += fmt::format("Starting at {}\n", date);
  out += "<<<|\n";
  out += fmt::format("Guided-RTC experiment harness (grtc-bench run): scene {}, one run per results.jsonl record\n",
                     experiment);
  out += "|>>>\n";
  out += fmt::format("{} is the random seed\n", seed);
  out += fmt::format("{} seconds per run\n", time_limit_s);
  out += "0 MB per run\n";
  out += fmt::format("{} runs per planner\n", runs_per_planner);
  out += fmt::format("{} seconds spent to collect the data\n", total_s);
  out += "0 enum types\n";
  out += fmt::format("{} planners\n", approaches.size());
  for (const std::string& name : approaches) {
    std::vector<const nlohmann::json*> runs = by_approach[name];
    std::sort(runs.begin(), runs.end(), [](const nlohmann::json* a, const nlohmann::json* b) {
      return a->value("run", 0) < b->value("run", 0);
    });
    out += token(name) + "\n";
    out += "2 common properties\n";
    out += fmt::format("time_limit = {}\n", time_limit_s);
    out += fmt::format("push_time_limit = {}\n", push_limit_s);
    out += fmt::format("{} properties for each run\n", std::size(kProperties));
    for (const Property& p : kProperties) out += fmt::format("{} {}\n", p.name, p.type);
    out += fmt::format("{} runs\n", runs.size());
    for (const nlohmann::json* r : runs) {
      for (const Property& p : kProperties) out += cell(*r, p.field) + "; ";
      out += "\n";
    }
    out += ".\n";
  }
  return out;
}

std::vector<std::string> writeOmplLogs(const std::string& results_dir, const std::vector<nlohmann::json>& records) {
  // A run recorded twice (a hand-merged file) counts once: the last copy.
  std::map<std::string, const nlohmann::json*> by_key;
  for (const nlohmann::json& r : records)
    if (isRecord(r)) by_key[runKey(r)] = &r;
  std::map<std::string, std::vector<nlohmann::json>> by_scene;
  for (const auto& [key, r] : by_key) by_scene[sceneIdOf(*r)].push_back(*r);
  const fs::path dir = fs::path(results_dir) / "ompl";
  std::error_code ec;
  fs::create_directories(dir, ec);
  const std::string host = hostName(), date = utcNow();
  std::vector<std::string> paths;
  for (const auto& [scene, runs] : by_scene) {
    std::string file = scene;
    std::replace(file.begin(), file.end(), '/', '_');
    const fs::path path = dir / (token(file) + ".log");
    std::ofstream out(path);
    out << omplLogText(scene, runs, host, date);
    if (!out) throw InputError(fmt::format("{}: cannot write the OMPL benchmark log", path.string()));
    paths.push_back(path.string());
  }
  return paths;
}

}  // namespace grtc::bench
