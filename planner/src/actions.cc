#include "grtc/planner/actions.h"

#include <fmt/format.h>

#include <cmath>

#include "grtc/common/errors.h"
#include "grtc/common/problem_limits.h"

namespace grtc::planner {

std::string describe(const HighLevelAction& a) {
  if (a.isReach()) return "reach the goal";
  const std::string to = fmt::format("push {} to ({:.3f}, {:.3f})", a.object, a.x, a.y);
  return a.target_radius_m ? fmt::format("{} within {:.3f} m", to, *a.target_radius_m) : to;
}

void validateAction(const sim::Scene& scene, const HighLevelAction& a) {
  if (a.isReach()) return;
  const int index = scene.objectIndex(a.object);
  if (index < 0) throw InputError(fmt::format("action '{}': unknown object '{}'", describe(a), a.object));
  if (index == scene.goalIndex())
    throw InputError(fmt::format("action '{}': '{}' is the goal object; reach it instead", describe(a), a.object));
  if (!std::isfinite(a.x) || !std::isfinite(a.y))
    throw InputError(fmt::format("action push {}: target ({}, {}) is not finite", a.object, a.x, a.y));
  if (a.target_radius_m &&
      !(*a.target_radius_m >= kMinTargetRadiusM && *a.target_radius_m <= kMaxTargetRadiusM))
    throw InputError(fmt::format("action push {}: target radius {} m not in {}..{} m", a.object, *a.target_radius_m,
                                 kMinTargetRadiusM, kMaxTargetRadiusM));
  const double r = scene.objects()[index].footprint_radius_m;
  if (!scene.shelf().containsDisc(a.x, a.y, r))
    throw InputError(fmt::format("action '{}': target is outside the shelf interior for an object of radius {} m",
                                 describe(a), r));
}

}  // namespace grtc::planner
