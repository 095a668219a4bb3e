#include "grtc/planner/actions.h"

#include <fmt/format.h>

#include <cmath>

#include "grtc/common/errors.h"

namespace grtc::planner {

std::string describe(const HighLevelAction& a) {
  if (a.isReach()) return "reach the goal";
  return fmt::format("push {} to ({:.3f}, {:.3f})", a.object, a.x, a.y);
}

void validateAction(const sim::Scene& scene, const HighLevelAction& a) {
  if (a.isReach()) return;
  const int index = scene.objectIndex(a.object);
  if (index < 0) throw InputError(fmt::format("action '{}': unknown object '{}'", describe(a), a.object));
  if (index == scene.goalIndex())
    throw InputError(fmt::format("action '{}': '{}' is the goal object; reach it instead", describe(a), a.object));
  if (!std::isfinite(a.x) || !std::isfinite(a.y))
    throw InputError(fmt::format("action push {}: target ({}, {}) is not finite", a.object, a.x, a.y));
  const double r = scene.objects()[index].footprint_radius_m;
  if (!scene.shelf().containsDisc(a.x, a.y, r))
    throw InputError(fmt::format("action '{}': target is outside the shelf interior for an object of radius {} m",
                                 describe(a), r));
}

}  // namespace grtc::planner
