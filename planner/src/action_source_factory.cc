#include "grtc/planner/action_source_factory.h"

#include <fmt/format.h>

#include "grtc/common/errors.h"
#include "grtc/planner/scripted_source.h"
#include "grtc/planner/straight_line_heuristic.h"

namespace grtc::planner {
namespace {

// No guidance: reach at once with the whole budget (the RRT / KPIECE
// baselines run through the system, e.g. with a robot bridge).
class NoGuidance : public ActionSource {
 public:
  std::optional<HighLevelAction> next(const sim::World&, const std::vector<ActionOutcome>&) override {
    return HighLevelAction::reach();
  }
  std::string name() const override { return "none"; }
};

}  // namespace

std::unique_ptr<ActionSource> makeActionSource(const std::string& spec, unsigned seed, HeuristicConfig config) {
  if (spec == "heuristic" || spec == "heuristic-paper") {
    config.variant = spec == "heuristic" ? HeuristicVariant::kImproved : HeuristicVariant::kPaper;
    return std::make_unique<StraightLineHeuristic>(config, seed);
  }
  if (spec == "none") return std::make_unique<NoGuidance>();
  const std::string scripted = "scripted:";
  if (spec.rfind(scripted, 0) == 0)
    return std::make_unique<ScriptedSource>(ScriptedSource::fromFile(spec.substr(scripted.size())));
  throw InputError(fmt::format("unknown action source '{}' (scripted:FILE, heuristic, heuristic-paper, none)", spec));
}

}  // namespace grtc::planner
