#include "grtc/planner/action_source_factory.h"

#include <fmt/format.h>

#include "grtc/common/errors.h"
#include "grtc/planner/scripted_source.h"
#include "grtc/planner/straight_line_heuristic.h"

namespace grtc::planner {

std::unique_ptr<ActionSource> makeActionSource(const std::string& spec, unsigned seed) {
  if (spec == "heuristic" || spec == "heuristic-paper") {
    HeuristicConfig config;
    config.variant = spec == "heuristic" ? HeuristicVariant::kImproved : HeuristicVariant::kPaper;
    return std::make_unique<StraightLineHeuristic>(config, seed);
  }
  const std::string scripted = "scripted:";
  if (spec.rfind(scripted, 0) == 0)
    return std::make_unique<ScriptedSource>(ScriptedSource::fromFile(spec.substr(scripted.size())));
  throw InputError(fmt::format("unknown action source '{}' (scripted:FILE, heuristic, heuristic-paper)", spec));
}

}  // namespace grtc::planner
