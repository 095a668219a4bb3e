#include "harness_report.h"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <ctime>
#include <filesystem>
#include <fstream>
#include <map>
#include <set>

#include "approaches.h"
#include "figure.h"
#include "ompl_log.h"
#include "grtc/common/errors.h"

namespace grtc::bench {
namespace fs = std::filesystem;
namespace {

// t_{0.975, dof} for dof 1..30 (checked against numerical integration of the
// t density, 9 decimals).
constexpr double kT975[30] = {12.706204736, 4.302652730, 3.182446305, 2.776445105, 2.570581836, 2.446911851,
                              2.364624252,  2.306004135, 2.262157163, 2.228138852, 2.200985160, 2.178812830,
                              2.160368656,  2.144786688, 2.131449546, 2.119905299, 2.109815578, 2.100922040,
                              2.093024054,  2.085963447, 2.079613845, 2.073873068, 2.068657610, 2.063898562,
                              2.059538553,  2.055529439, 2.051830516, 2.048407142, 2.045229642, 2.042272456};

struct Samples {  // the raw values behind one GroupStats
  int runs = 0, successes = 0;
  double time_limit_s = 0;
  std::vector<double> time_all, time_successful, guidance_all, proposed, successful_actions, guidance;
};

void add(Samples& s, const nlohmann::json& r) {
  const bool ok = r.at("success").get<bool>();
  const double limit = r.at("time_limit_s").get<double>();
  const double t = r.at("planning_time_s").get<double>();
  ++s.runs;
  s.time_limit_s = std::max(s.time_limit_s, limit);
  s.time_all.push_back(ok ? t : limit);
  if (ok) {
    ++s.successes;
    s.time_successful.push_back(t);
  }
  auto number = [&](const char* key) -> std::optional<double> {
    if (!r.contains(key) || !r.at(key).is_number()) return std::nullopt;
    return r.at(key).get<double>();
  };
  const std::optional<double> guidance = number("guidance_time_s");
  s.guidance_all.push_back(guidance.value_or(0.0));
  if (guidance) s.guidance.push_back(*guidance);
  if (auto v = number("proposed_actions")) s.proposed.push_back(*v);
  if (auto v = number("successful_actions")) s.successful_actions.push_back(*v);
}

GroupStats statsOf(const Samples& s) {
  GroupStats g;
  g.runs = s.runs;
  g.successes = s.successes;
  g.time_limit_s = s.time_limit_s;
  g.time_all = sampleStats(s.time_all);
  g.time_successful = sampleStats(s.time_successful);
  g.guidance_all = sampleStats(s.guidance_all);
  g.proposed_actions = sampleStats(s.proposed);
  g.successful_actions = sampleStats(s.successful_actions);
  g.guidance_time = sampleStats(s.guidance);
  return g;
}

std::string meanCi(const SampleStats& s) {
  if (s.n == 0) return "-";
  if (s.n == 1) return fmt::format("{:.1f} (n = 1)", s.mean);
  return fmt::format("{:.1f} ± {:.1f}", s.mean, s.ci95);
}

std::string meanSd(const SampleStats& s) {
  if (s.n == 0) return "-";
  if (s.n == 1) return fmt::format("{:.1f}", s.mean);
  return fmt::format("{:.1f} (sd {:.1f})", s.mean, s.sd);
}

std::string utcDate(long long utime) {
  const std::time_t t = static_cast<std::time_t>(utime / 1000000);
  std::tm utc{};
  gmtime_r(&t, &utc);
  char buf[32];
  std::strftime(buf, sizeof buf, "%Y-%m-%d %H:%M UTC", &utc);
  return buf;
}

std::string joinSeconds(const std::vector<double>& v) {
  std::string out;
  for (double x : v) out += (out.empty() ? "" : ", ") + fmt::format("{} s", x);
  return out;
}

// A set's name in the report; records from before scene sets (and hand-made
// ones) may have none.
std::string setLabel(const std::string& set) { return set.empty() ? "(no set)" : set; }

std::string plural(size_t n, const char* one, const char* many) {
  return fmt::format("{} {}", n, n == 1 ? one : many);
}

}  // namespace

double studentT975(int dof) {
  if (dof < 1) return std::numeric_limits<double>::quiet_NaN();
  if (dof <= 30) return kT975[dof - 1];
  // Cornish-Fisher expansion around the normal quantile (Abramowitz and
  // Stegun 26.7.5): below 1e-6 off for dof > 30.
  const double z = 1.959963984540054, v = dof;
  const double z3 = z * z * z, z5 = z3 * z * z, z7 = z5 * z * z, z9 = z7 * z * z;
  return z + (z3 + z) / (4 * v) + (5 * z5 + 16 * z3 + 3 * z) / (96 * v * v) +
         (3 * z7 + 19 * z5 + 17 * z3 - 15 * z) / (384 * v * v * v) +
         (79 * z9 + 776 * z7 + 1482 * z5 - 1920 * z3 - 945 * z) / (92160 * v * v * v * v);
}

SampleStats sampleStats(const std::vector<double>& values) {
  SampleStats s;
  s.n = static_cast<int>(values.size());
  if (s.n == 0) return s;
  double sum = 0;
  for (double v : values) sum += v;
  s.mean = sum / s.n;
  if (s.n < 2) return s;
  double squares = 0;
  for (double v : values) squares += (v - s.mean) * (v - s.mean);
  s.sd = std::sqrt(squares / (s.n - 1));
  s.ci95 = studentT975(s.n - 1) * s.sd / std::sqrt(static_cast<double>(s.n));
  return s;
}

Report buildReport(const ResultsFileContents& contents, const std::string& results_path) {
  Report rep;
  rep.results_path = results_path;
  rep.malformed_lines = contents.malformed_lines + (contents.truncated_tail ? 1 : 0);

  std::set<std::string> seen;
  std::vector<const nlohmann::json*> records;
  std::set<std::pair<double, double>> limits;
  for (const nlohmann::json& r : contents.records) {
    if (!seen.insert(runKey(r)).second) {
      ++rep.duplicates;
      continue;
    }
    records.push_back(&r);
    limits.insert({r.at("time_limit_s").get<double>(), r.at("push_time_limit_s").get<double>()});
  }
  rep.records = static_cast<int>(records.size());
  auto label = [&](const nlohmann::json& r) {
    const std::string name = r.at("approach").get<std::string>();
    if (limits.size() < 2) return name;
    return fmt::format("{} [{} s, push {} s]", name, r.at("time_limit_s").get<double>(),
                       r.at("push_time_limit_s").get<double>());
  };

  std::set<std::string> scenes, hosts;
  std::set<double> time_limits, push_limits;
  for (const nlohmann::json* r : records) {
    const std::string l = label(*r);
    if (std::find(rep.approaches.begin(), rep.approaches.end(), l) == rep.approaches.end()) rep.approaches.push_back(l);
    scenes.insert(sceneIdOf(*r));
    if (r->contains("host") && r->at("host").is_string()) hosts.insert(r->at("host").get<std::string>());
    time_limits.insert(r->at("time_limit_s").get<double>());
    push_limits.insert(r->at("push_time_limit_s").get<double>());
    if (r->contains("utime") && r->at("utime").is_number_integer()) {
      const long long u = r->at("utime").get<long long>();
      rep.first_utime = rep.first_utime == 0 ? u : std::min(rep.first_utime, u);
      rep.last_utime = std::max(rep.last_utime, u);
    }
  }
  // Registered approaches in registration order (baselines first, as in the
  // paper's figure), then the rest as first seen.
  std::stable_sort(rep.approaches.begin(), rep.approaches.end(), [](const std::string& a, const std::string& b) {
    return approachRank(a.substr(0, a.find(' '))) < approachRank(b.substr(0, b.find(' ')));
  });
  rep.scenes.assign(scenes.begin(), scenes.end());
  std::map<std::string, std::string> set_of_scene;
  for (const nlohmann::json* r : records) set_of_scene[sceneIdOf(*r)] = sceneSetOf(*r);
  std::set<std::string> sets;
  for (const auto& [scene, set] : set_of_scene) sets.insert(set);
  rep.scene_sets.assign(sets.begin(), sets.end());
  for (const std::string& scene : rep.scenes)
    rep.scene_set_of.push_back(static_cast<int>(
        std::lower_bound(rep.scene_sets.begin(), rep.scene_sets.end(), set_of_scene[scene]) - rep.scene_sets.begin()));
  rep.hosts.assign(hosts.begin(), hosts.end());
  rep.time_limits_s.assign(time_limits.begin(), time_limits.end());
  rep.push_time_limits_s.assign(push_limits.begin(), push_limits.end());

  auto approachIndex = [&](const std::string& l) {
    return std::find(rep.approaches.begin(), rep.approaches.end(), l) - rep.approaches.begin();
  };
  auto sceneIndex = [&](const std::string& s) {
    return std::lower_bound(rep.scenes.begin(), rep.scenes.end(), s) - rep.scenes.begin();
  };
  std::vector<Samples> overall(rep.approaches.size());
  std::vector<std::vector<Samples>> per_set(rep.scene_sets.size(), std::vector<Samples>(rep.approaches.size()));
  std::vector<std::vector<Samples>> per_scene(rep.scenes.size(), std::vector<Samples>(rep.approaches.size()));
  for (const nlohmann::json* r : records) {
    const auto a = approachIndex(label(*r));
    const auto s = sceneIndex(sceneIdOf(*r));
    add(overall[a], *r);
    add(per_set[rep.scene_set_of[s]][a], *r);
    add(per_scene[s][a], *r);
  }
  for (const Samples& s : overall) rep.overall.push_back(statsOf(s));
  for (const auto& row : per_set) {
    rep.per_set.emplace_back();
    for (const Samples& s : row) rep.per_set.back().push_back(statsOf(s));
  }
  for (const auto& row : per_scene) {
    rep.per_scene.emplace_back();
    for (const Samples& s : row) rep.per_scene.back().push_back(statsOf(s));
  }
  return rep;
}

std::string reportMarkdown(const Report& rep, const std::string& figure_png) {
  std::string md = "# GRTC experiment report\n\n";
  md += fmt::format("From `{}`: {} runs of {} on {}", rep.results_path, rep.records,
                    plural(rep.approaches.size(), "approach", "approaches"), plural(rep.scenes.size(), "scene", "scenes"));
  if (rep.scene_sets.size() > 1) {
    std::string sets;
    for (const std::string& s : rep.scene_sets) sets += (sets.empty() ? "" : ", ") + setLabel(s);
    md += fmt::format(" in {} ({})", plural(rep.scene_sets.size(), "scene set", "scene sets"), sets);
  }
  if (rep.first_utime > 0) {
    const std::string first = utcDate(rep.first_utime), last = utcDate(rep.last_utime);
    md += first == last ? ", " + first : fmt::format(", {} to {}", first, last);
  }
  if (!rep.hosts.empty()) {
    std::string hosts;
    for (const std::string& h : rep.hosts) hosts += (hosts.empty() ? "" : ", ") + h;
    md += fmt::format(", on {}", hosts);
  }
  md += fmt::format(". Time limit T_overall: {}; T_pushing: {}.", joinSeconds(rep.time_limits_s),
                    joinSeconds(rep.push_time_limits_s));
  if (rep.malformed_lines > 0 || rep.duplicates > 0)
    md += fmt::format(" Skipped: {} malformed lines, {} duplicate records.", rep.malformed_lines, rep.duplicates);
  md += "\n\n## All scenes\n\n";
  md += "| approach | runs | success | planning time, all runs (s) | planning time, successful runs (s) | "
        "proposed actions | successful actions | guidance time (s) |\n";
  md += "|---|---:|---:|---:|---:|---:|---:|---:|\n";
  for (size_t a = 0; a < rep.approaches.size(); ++a) {
    const GroupStats& g = rep.overall[a];
    md += fmt::format("| {} | {} | {:.0f} % ({}) | {} | {} | {} | {} | {} |\n", rep.approaches[a], g.runs,
                      g.successPercent(), g.successes, meanCi(g.time_all), meanCi(g.time_successful),
                      meanSd(g.proposed_actions), meanSd(g.successful_actions), meanSd(g.guidance_time));
  }
  md += "\nPlanning time: mean ± half-width of the 95 % confidence interval (Student t, n - 1 degrees of "
        "freedom). *All runs* counts a failed run at its time limit, as the paper's Fig. 5 does; *successful "
        "runs* leaves the failures out (n = the successes). The planning time of a guided approach is its whole "
        "session: guidance, action planning and the reach. Proposed and successful actions, guidance time: "
        "mean and sample sd (n - 1) over all runs of the approach, successful or not (the paper's Table I); "
        "`-`: the approach proposes no actions.\n\n";

  if (rep.scene_sets.size() > 1) {
    md += "## Per scene set\n\nEach set's runs alone, side by side: success rate (successes) and mean planning time "
          "± 95 % CI half-width in seconds, over all runs (failures at the limit) and over the successful runs.\n\n"
          "| approach |";
    for (const std::string& set : rep.scene_sets)
      md += fmt::format(" {0}: success | {0}: time, all runs (s) | {0}: time, successful (s) |", setLabel(set));
    md += "\n|---|";
    for (size_t i = 0; i < rep.scene_sets.size(); ++i) md += "---:|---:|---:|";
    md += "\n";
    for (size_t a = 0; a < rep.approaches.size(); ++a) {
      md += fmt::format("| {} |", rep.approaches[a]);
      for (size_t set = 0; set < rep.scene_sets.size(); ++set) {
        const GroupStats& g = rep.per_set[set][a];
        md += g.runs == 0 ? " - | - | - |"
                          : fmt::format(" {:.0f} % ({}/{}) | {} | {} |", g.successPercent(), g.successes, g.runs,
                                        meanCi(g.time_all), meanCi(g.time_successful));
      }
      md += "\n";
    }
    md += "\n";
  }

  md += "## Per scene\n\nEach cell: successes / runs · mean planning time over all runs (failures at the limit) "
        "± 95 % CI half-width, in seconds.\n\n| scene |";
  for (const std::string& a : rep.approaches) md += fmt::format(" {} |", a);
  md += "\n|---|";
  for (size_t a = 0; a < rep.approaches.size(); ++a) md += "---:|";
  md += "\n";
  for (size_t s = 0; s < rep.scenes.size(); ++s) {
    md += fmt::format("| {} |", rep.scenes[s]);
    for (const GroupStats& g : rep.per_scene[s])
      md += g.runs == 0 ? " - |" : fmt::format(" {}/{} · {} |", g.successes, g.runs, meanCi(g.time_all));
    md += "\n";
  }
  if (!figure_png.empty())
    md += fmt::format("\n![Success rate (top) and mean planning time with 95 % CI (bottom) per scene]({})\n",
                      figure_png);
  return md;
}

ReportFiles writeReport(const std::string& results_dir, const std::string& out_prefix) {
  const fs::path results = fs::path(results_dir) / "results.jsonl";
  if (!fs::is_regular_file(results)) throw InputError(fmt::format("{}: no such file", results.string()));
  ReportFiles files;
  files.report = buildReport(readResultsFile(results.string()), results.string());
  if (files.report.records == 0)
    throw InputError(fmt::format("{}: no records ({} malformed lines)", results.string(),
                                 files.report.malformed_lines));
  const std::string prefix = out_prefix.empty() ? (fs::path(results_dir) / "").string() : out_prefix;
  files.markdown_path = prefix + "report.md";
  files.svg_path = prefix + "figure.svg";
  files.png_path = prefix + "figure.png";
  if (const fs::path parent = fs::path(files.markdown_path).parent_path(); !parent.empty()) {
    std::error_code ec;
    fs::create_directories(parent, ec);
  }
  writeFigure(files.report, files.svg_path, files.png_path);
  files.markdown = reportMarkdown(files.report, fs::path(files.png_path).filename().string());
  std::ofstream out(files.markdown_path);
  out << files.markdown;
  if (!out) throw InputError(fmt::format("{}: cannot write", files.markdown_path));
  files.ompl_logs = writeOmplLogs(results_dir, readResultsFile(results.string()).records);
  return files;
}

}  // namespace grtc::bench
