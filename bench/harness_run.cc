#include "harness_run.h"

#include <fmt/format.h>
#include <unistd.h>

#include <chrono>
#include <cmath>
#include <ctime>
#include <filesystem>
#include <fstream>
#include <algorithm>
#include <map>
#include <thread>

#include "grtc/common/errors.h"
#include "grtc/sim/scene.h"
#include "harness_progress.h"
#include "ompl_log.h"
#include "results_file.h"
#include "worker_pool.h"

namespace grtc::bench {
namespace fs = std::filesystem;
std::string hostName() {
  char buf[256] = {};
  if (::gethostname(buf, sizeof buf - 1) != 0) return "unknown";
  return buf;
}

namespace {

long long utimeNow() {
  return std::chrono::duration_cast<std::chrono::microseconds>(
             std::chrono::system_clock::now().time_since_epoch())
      .count();
}

std::string sceneName(const std::string& scene_file) { return fs::path(scene_file).stem().string(); }

std::string specKey(const RunSpec& s) {
  return runKey(sceneIdOfFile(s.scene_file), s.approach, s.run_index, s.time_limit_s, s.push_time_limit_s);
}

std::string describeRun(const RunSpec& s) {
  return fmt::format("{} {} run {}", sceneIdOfFile(s.scene_file), s.approach, s.run_index);
}

std::vector<std::string> allFiles(const std::vector<SceneSet>& sets) {
  std::vector<std::string> files;
  for (const SceneSet& set : sets) files.insert(files.end(), set.files.begin(), set.files.end());
  return files;
}

std::string joined(const std::vector<std::string>& v, const char* sep) {
  std::string out;
  for (const std::string& x : v) out += (out.empty() ? "" : sep) + x;
  return out;
}

template <class T>
nlohmann::ordered_json orNull(const std::optional<T>& v) {
  return v ? nlohmann::ordered_json(*v) : nlohmann::ordered_json(nullptr);
}

void positiveSeconds(double v, const char* flag) {
  if (!(v > 0) || !std::isfinite(v))
    throw InputError(fmt::format("{}: must be a positive number of seconds, got {}", flag, v));
}

// The child's stdout must be exactly one line holding the record of the run
// it was asked for; returns that line, or nullopt with `problem` set.
std::optional<std::string> acceptChildOutput(const FinishedWorker& f, const RunSpec& spec, std::string& problem) {
  if (!f.exitedCleanly()) {
    problem = f.statusText();
    return std::nullopt;
  }
  const size_t nl = f.out.find('\n');
  if (f.out.empty() || nl + 1 != f.out.size()) {
    problem = f.out.empty() ? "printed nothing" : "did not print exactly one line";
    return std::nullopt;
  }
  std::string line = f.out.substr(0, nl);
  const nlohmann::json j = nlohmann::json::parse(line, nullptr, false);
  if (!isRecord(j)) {
    problem = "printed something that is not a record";
    return std::nullopt;
  }
  if (runKey(j) != specKey(spec)) {
    problem = fmt::format("printed the record of another run ({})", runKey(j));
    return std::nullopt;
  }
  return line;
}

std::string indentedTail(const std::string& text, int max_lines) {
  std::vector<std::string> lines;
  size_t begin = 0;
  while (begin < text.size()) {
    size_t end = text.find('\n', begin);
    if (end == std::string::npos) end = text.size();
    if (end > begin) lines.push_back(text.substr(begin, end - begin));
    begin = end + 1;
  }
  std::string out;
  const size_t first = lines.size() > static_cast<size_t>(max_lines) ? lines.size() - max_lines : 0;
  for (size_t i = first; i < lines.size(); ++i) out += "\n    " + lines[i];
  return out.empty() ? " (stderr empty)" : out;
}

// run.json keeps every invocation (the first one and each resume), so the
// record shows which commands produced the results.
void appendInvocation(const HarnessOptions& o, const std::vector<SceneSet>& sets, int already, int to_run) {
  const std::vector<std::string> scenes = allFiles(sets);
  nlohmann::ordered_json set_list = nlohmann::ordered_json::array();
  for (const SceneSet& set : sets)
    set_list.push_back({{"name", set.name}, {"dir", set.dir}, {"scenes", set.files.size()}});
  const fs::path path = fs::path(o.out_dir) / "run.json";
  nlohmann::ordered_json doc = {{"harness_version", kHarnessVersion}, {"invocations", nlohmann::json::array()}};
  if (std::ifstream in(path); in) {
    auto old = nlohmann::ordered_json::parse(in, nullptr, false);
    if (old.is_object() && old.contains("invocations") && old["invocations"].is_array()) doc = old;
  }
  const std::time_t now = std::time(nullptr);
  std::tm utc{};
  gmtime_r(&now, &utc);
  char when[32];
  std::strftime(when, sizeof when, "%Y-%m-%dT%H:%M:%SZ", &utc);
  nlohmann::ordered_json inv = {
      {"command_line", o.command_line},
      {"start_time_utc", when},
      {"start_utime", utimeNow()},
      {"host", hostName()},
      {"flags",
       {{"scenes_dir", joined(o.scene_dirs, ",")}, {"approaches", o.approaches}, {"runs", o.runs},
        {"time_limit_s", o.time_limit_s}, {"push_time_limit_s", o.push_time_limit_s}, {"jobs", o.jobs},
        {"seed", o.seed}, {"profile", o.profile.empty() ? nlohmann::ordered_json(nullptr) : nlohmann::ordered_json(o.profile)}}},
      {"scene_sets", set_list},
      {"scenes", scenes},
      {"already_recorded", already},
      {"to_run", to_run}};
  doc["invocations"].push_back(inv);
  const fs::path tmp = path.string() + ".tmp";
  {
    std::ofstream out(tmp);
    out << doc.dump(2) << "\n";
    if (!out) throw InputError(fmt::format("{}: cannot write", tmp.string()));
  }
  fs::rename(tmp, path);
}

}  // namespace

Profile findProfile(const std::string& name) {
  if (name == "quick") return {3, 60.0, 10.0, kDefaultSceneSets};
  if (name == "paper") return {10, 300.0, 10.0, kDefaultSceneSets};
  throw InputError(fmt::format("--profile: unknown profile '{}' (quick, paper)", name));
}

std::vector<std::string> listScenes(const std::string& dir) {
  std::error_code ec;
  if (!fs::is_directory(dir, ec)) throw InputError(fmt::format("--scenes: '{}' is not a directory", dir));
  std::vector<std::string> scenes;
  for (const auto& entry : fs::directory_iterator(dir, ec))
    if (entry.path().extension() == ".xml" && !entry.is_directory()) scenes.push_back(entry.path().string());
  if (ec) throw InputError(fmt::format("--scenes: cannot list '{}': {}", dir, ec.message()));
  if (scenes.empty()) throw InputError(fmt::format("--scenes: no .xml scene files in '{}'", dir));
  std::sort(scenes.begin(), scenes.end());
  return scenes;
}

std::vector<std::string> parseSceneDirList(const std::string& list) {
  std::vector<std::string> dirs;
  size_t begin = 0;
  while (true) {
    const size_t comma = list.find(',', begin);
    const std::string dir = list.substr(begin, comma == std::string::npos ? std::string::npos : comma - begin);
    if (dir.empty()) throw InputError(fmt::format("--scenes: empty directory name in '{}'", list));
    if (std::find(dirs.begin(), dirs.end(), dir) != dirs.end())
      throw InputError(fmt::format("--scenes: '{}' is given twice", dir));
    dirs.push_back(dir);
    if (comma == std::string::npos) break;
    begin = comma + 1;
  }
  return dirs;
}

std::vector<SceneSet> listSceneSets(const std::vector<std::string>& dirs) {
  if (dirs.empty()) throw InputError("--scenes: no scene directory given");
  std::vector<SceneSet> sets;
  for (const std::string& dir : dirs) {
    SceneSet set{"", dir, listScenes(dir)};
    // As the records name it: from the absolute path (a run's scene_file).
    set.name = sceneSetOfFile(fs::absolute(set.files.front()).lexically_normal().string());
    for (const SceneSet& other : sets)
      if (other.name == set.name)
        throw InputError(fmt::format("--scenes: '{}' and '{}' are both scene set '{}' (a set is named by its "
                                     "directory; scene ids must be unique)", other.dir, dir, set.name));
    sets.push_back(std::move(set));
  }
  return sets;
}

void validate(const HarnessOptions& o) {
  if (o.runs < 1) throw InputError(fmt::format("--runs: must be at least 1, got {}", o.runs));
  positiveSeconds(o.time_limit_s, "--time-limit");
  positiveSeconds(o.push_time_limit_s, "--push-time-limit");
  if (o.jobs < 1) throw InputError(fmt::format("--jobs: must be at least 1, got {}", o.jobs));
  if (o.out_dir.empty()) throw InputError("--out: a results directory is required");
  if (o.approaches.empty()) throw InputError("--approaches: no approach given");
  const std::vector<SceneSet> sets = listSceneSets(o.scene_dirs);
  const std::vector<std::string> scenes = allFiles(sets);
  std::map<std::string, std::string> by_stem;  // stem -> its first scene set
  std::string clash;
  for (const SceneSet& set : sets)
    for (const std::string& f : set.files)
      if (auto [it, fresh] = by_stem.emplace(sceneName(f), set.name); !fresh && clash.empty())
        clash = fmt::format("'{}' is in sets '{}' and '{}'", sceneName(f), it->second, set.name);
  for (const std::string& name : o.approaches) {
    const ApproachInfo& a = findApproach(name);
    // An approach with an argument (grtc-scripted:DIR) keys its files by the
    // scene file's name alone, which two sets may share.
    if (a.takesArgument() && !clash.empty())
      throw InputError(fmt::format("approach {}: finds its files by scene name, and scene {}: run the sets "
                                   "separately", name, clash));
    if (a.check) a.check(name, scenes);
  }
  for (const std::string& s : scenes) sim::Scene::loadFile(s);  // a bad scene fails now, not in every child
}

nlohmann::ordered_json makeRecord(const RunSpec& spec, const RunOutcome& out, double wall_s) {
  nlohmann::ordered_json r = {
      {"harness_version", kHarnessVersion},
      {"scene", sceneName(spec.scene_file)},
      {"scene_set", sceneSetOfFile(spec.scene_file)},
      {"scene_file", spec.scene_file},
      {"approach", spec.approach},
      {"run", spec.run_index},
      {"seed", spec.seed},
      {"success", out.success},
      {"planning_time_s", out.planning_time_s},
      {"time_limit_s", spec.time_limit_s},
      {"push_time_limit_s", spec.push_time_limit_s},
      {"failure_reason", out.success ? nlohmann::ordered_json(nullptr)
                                     : nlohmann::ordered_json(out.failure_reason.empty() ? "unknown"
                                                                                         : out.failure_reason)},
      {"proposed_actions", orNull(out.proposed_actions)},
      {"successful_actions", orNull(out.successful_actions)},
      {"guidance_time_s", orNull(out.guidance_time_s)},
      {"action_planning_time_s", orNull(out.action_planning_time_s)},
      {"reach_time_s", orNull(out.reach_time_s)},
      {"propagations", orNull(out.propagations)},
      {"wall_time_s", wall_s},
      {"host", hostName()},
      {"utime", utimeNow()}};
  for (const auto& [key, value] : out.extra.items()) {
    if (r.contains(key))
      throw std::logic_error(fmt::format("approach {}: extra field '{}' clashes with a record field", spec.approach, key));
    r[key] = value;
  }
  return r;
}

nlohmann::ordered_json runOne(const RunSpec& spec) {
  const ApproachInfo& approach = findApproach(spec.approach);
  const auto t0 = std::chrono::steady_clock::now();
  const RunOutcome outcome = approach.run(spec);
  return makeRecord(spec, outcome, std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count());
}

std::vector<std::string> processCommandLine() {
  std::ifstream in("/proc/self/cmdline", std::ios::binary);
  std::vector<std::string> args;
  for (std::string arg; std::getline(in, arg, '\0');) args.push_back(arg);
  return args;
}

void runOneToStdout(const RunSpec& spec) {
  std::fflush(stdout);
  const int record_fd = ::dup(1);
  if (record_fd < 0 || ::dup2(2, 1) < 0) throw std::runtime_error("run-one: cannot redirect stdout");
  nlohmann::ordered_json record;
  try {
    record = runOne(spec);
  } catch (...) {
    std::fflush(stdout);
    ::dup2(record_fd, 1);
    ::close(record_fd);
    throw;
  }
  std::fflush(stdout);
  ::dup2(record_fd, 1);
  ::close(record_fd);
  std::printf("%s\n", record.dump().c_str());
  std::fflush(stdout);
}

std::vector<std::string> runOneArgv(const std::string& exe, const RunSpec& s) {
  // {} prints doubles so that they read back exactly: the child's record key
  // must equal the parent's.
  return {exe, "run-one", "--scene", s.scene_file, "--approach", s.approach, "--run", std::to_string(s.run_index),
          "--seed", std::to_string(s.seed), "--time-limit", fmt::format("{}", s.time_limit_s),
          "--push-time-limit", fmt::format("{}", s.push_time_limit_s), "--out", s.results_dir};
}

double childDeadline(const RunSpec& spec) { return 2.0 * spec.time_limit_s + 120.0; }

HarnessSummary runHarness(const HarnessOptions& o) {
  validate(o);
  const std::vector<SceneSet> sets = listSceneSets(o.scene_dirs);
  const std::vector<std::string> scenes = allFiles(sets);
  std::error_code ec;
  fs::create_directories(o.out_dir, ec);
  if (ec) throw InputError(fmt::format("--out: cannot create '{}': {}", o.out_dir, ec.message()));
  ResultsAppender results((fs::path(o.out_dir) / "results.jsonl").string());

  HarnessProgress progress(o.progress, 0, o.jobs);  // for messages until the plan is known
  const ResultsFileContents& old = results.existing();
  if (old.truncated_tail) progress.message("results.jsonl: cut a truncated last line (an interrupted append)");
  if (old.malformed_lines > 0)
    progress.message(fmt::format("warning: results.jsonl: {} malformed lines kept as they are (not counted as runs)",
                                 old.malformed_lines));

  std::map<std::string, unsigned> recorded_seeds;
  for (const auto& r : old.records)
    recorded_seeds[runKey(r)] = r.contains("seed") && r["seed"].is_number_unsigned() ? r["seed"].get<unsigned>() : 0u;
  HarnessSummary summary;
  std::vector<RunSpec> todo;
  int other_seed = 0;
  for (int run = 0; run < o.runs; ++run) {
    for (const std::string& scene : scenes) {
      for (const std::string& approach : o.approaches) {
        RunSpec spec{fs::absolute(scene).lexically_normal().string(), approach, run, o.seed + static_cast<unsigned>(run),
                     o.time_limit_s, o.push_time_limit_s, fs::absolute(o.out_dir).lexically_normal().string()};
        ++summary.total;
        auto found = recorded_seeds.find(specKey(spec));
        if (found == recorded_seeds.end()) {
          todo.push_back(std::move(spec));
          continue;
        }
        ++summary.already_recorded;
        if (found->second != spec.seed) ++other_seed;
      }
    }
  }
  if (other_seed > 0)
    progress.message(fmt::format("warning: {} recorded runs used another base seed than --seed {}; kept (the seed is "
                                 "not part of a run's key)", other_seed, o.seed));
  const unsigned cores = std::thread::hardware_concurrency();
  if (cores > 0 && static_cast<unsigned>(o.jobs) > cores)
    progress.message(fmt::format("warning: --jobs {} > {} cores: runs will compete for CPU within their wall-clock "
                                 "budgets", o.jobs, cores));
  appendInvocation(o, sets, summary.already_recorded, static_cast<int>(todo.size()));
  std::vector<std::string> set_names;
  for (const SceneSet& set : sets) set_names.push_back(fmt::format("{} ({})", set.name, set.files.size()));
  progress.message(fmt::format("grtc-bench run: {} runs ({} scene(s) in {} x {} approach(es) x {} run(s)), {} already "
                               "recorded, {} to run, {} at a time; results in {}",
                               summary.total, scenes.size(), joined(set_names, ", "), o.approaches.size(), o.runs,
                               summary.already_recorded, todo.size(), o.jobs, o.out_dir));

  progress = HarnessProgress(o.progress, static_cast<int>(todo.size()), o.jobs);
  WorkerPool pool;
  size_t next = 0;
  while (next < todo.size() || pool.running() > 0) {
    while (pool.running() < static_cast<size_t>(o.jobs) && next < todo.size()) {
      pool.start(next, runOneArgv(o.worker_exe, todo[next]), childDeadline(todo[next]));
      ++next;
    }
    for (const FinishedWorker& f : pool.poll(1000)) {
      const RunSpec& spec = todo[f.id];
      std::string problem;
      const std::optional<std::string> line = acceptChildOutput(f, spec, problem);
      if (!line) {
        ++summary.unrecorded;
        progress.message(fmt::format("warning: {} not recorded: its process {}; stderr tail:{}", describeRun(spec),
                                     problem, indentedTail(f.err_tail, 8)));
        progress.finished(describeRun(spec), "NOT RECORDED", false, f.wall_s, static_cast<int>(pool.running()));
        continue;
      }
      results.appendLine(*line);
      ++summary.recorded;
      const nlohmann::json record = nlohmann::json::parse(*line);
      const bool ok = record.at("success").get<bool>();
      if (ok) ++summary.successes;
      const nlohmann::json reason = record.value("failure_reason", nlohmann::json());
      const std::string outcome =
          ok ? fmt::format("ok in {:.1f} s", record.at("planning_time_s").get<double>())
             : fmt::format("failed ({})", reason.is_string() ? reason.get<std::string>() : reason.dump());
      progress.finished(describeRun(spec), outcome, ok, f.wall_s, static_cast<int>(pool.running()));
    }
    progress.tick(static_cast<int>(pool.running()));
  }
  progress.close();
  const std::vector<std::string> ompl_logs =
      writeOmplLogs(o.out_dir, readResultsFile((fs::path(o.out_dir) / "results.jsonl").string()).records);
  progress.message(fmt::format("OMPL benchmark logs (ompl_benchmark_statistics reads them): {} experiments in {}",
                               ompl_logs.size(), (fs::path(o.out_dir) / "ompl").string()));
  progress.message(fmt::format("grtc-bench run: {} recorded ({} successes), {} already there, {} not recorded{}",
                               summary.recorded, summary.successes, summary.already_recorded, summary.unrecorded,
                               summary.unrecorded > 0 ? " (re-run the same command to retry them)" : ""));
  return summary;
}

}  // namespace grtc::bench
