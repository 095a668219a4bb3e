#include "grtc/planner/tuning_options.h"

#include <fmt/format.h>

#include <algorithm>
#include <stdexcept>

#include "grtc/common/errors.h"

namespace grtc::planner {

void applyTuningOptions(const std::string& options, HeuristicConfig& hc, GuidedConfig& gc, const std::string& what) {
  size_t begin = 0;
  while (begin <= options.size()) {
    const size_t end = std::min(options.find('+', begin), options.size());
    const std::string item = options.substr(begin, end - begin);
    begin = end + 1;
    const size_t eq = item.find('=');
    if (eq == std::string::npos)
      throw InputError(fmt::format("{}: '{}' is not KEY=VALUE", what, item));
    const std::string key = item.substr(0, eq), text = item.substr(eq + 1);
    double value = 0.0;
    try {
      size_t used = 0;
      value = std::stod(text, &used);
      if (used != text.size()) throw std::invalid_argument(text);
    } catch (const std::exception&) {
      throw InputError(fmt::format("{}: {}: '{}' is not a number", what, key, text));
    }
    if (key == "reach_probe_s") gc.reach_probe_s = value;
    else if (key == "short_blocked_probes") gc.short_blocked_probes = value != 0;
    else if (key == "blocked_probe_sampling_s") gc.blocked_probe_sampling_s = value;
    else if (key == "blocked_probe_paths") gc.blocked_probe_paths = static_cast<int>(value);
    else if (key == "reach_probe_share") gc.reach_probe_share = value;
    else if (key == "reach_attempt_s") gc.reach_attempt_s = value;
    else if (key == "retreat_m") gc.retreat_m = value;
    else if (key == "approach_limit_s") gc.approach_limit_s = value;
    else if (key == "push_limit_s") gc.push_limit_s = value;
    else if (key == "retries_per_object") hc.retries_per_object = static_cast<int>(value);
    else if (key == "remembered_lines") hc.remembered_lines = static_cast<int>(value);
    else if (key == "via_front_lines") hc.via_front_lines = value != 0;
    else if (key == "predict_next_line") hc.predict_next_line = value != 0;
    else if (key == "more_candidates_when_filtered") hc.more_candidates_when_filtered = value != 0;
    else if (key == "candidates") hc.candidates = static_cast<int>(value);
    else if (key == "max_approach_checks") hc.max_approach_checks = static_cast<int>(value);
    else
      throw InputError(fmt::format("{}: unknown option '{}' (reach_probe_s, short_blocked_probes, "
                                   "blocked_probe_sampling_s, blocked_probe_paths, reach_probe_share, reach_attempt_s, "
                                   "retreat_m, approach_limit_s, push_limit_s, retries_per_object, remembered_lines, via_front_lines, "
                                   "predict_next_line, more_candidates_when_filtered, candidates, max_approach_checks)",
                                   what, key));
  }
  validate(gc);
  StraightLineHeuristic check(hc, 1);  // throws for a heuristic setting out of range
}

}  // namespace grtc::planner
