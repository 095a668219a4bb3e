#include "grtc/console/change_report.h"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <map>
#include <utility>

namespace grtc::console {

double ObjectMove::distance_m() const { return std::hypot(to_x - from_x, to_y - from_y); }

ChangeReport changeReport(const grtc_msgs::world_state_t& before, const grtc_msgs::world_state_t& after,
                          const std::string& action, const std::string& pushed, double target_x, double target_y,
                          double target_radius_m) {
  ChangeReport r;
  r.action = action;
  r.pushed = pushed;
  r.target_x = target_x, r.target_y = target_y, r.target_radius_m = target_radius_m;
  std::map<std::string, std::pair<double, double>> was;
  for (size_t i = 0; i < before.object_names.size() && i < before.object_poses.size(); ++i)
    was[before.object_names[i]] = {before.object_poses[i][0], before.object_poses[i][1]};
  for (size_t i = 0; i < after.object_names.size() && i < after.object_poses.size(); ++i) {
    const std::string& name = after.object_names[i];
    const auto it = was.find(name);
    if (it == was.end()) continue;
    ObjectMove m{name, it->second.first, it->second.second, after.object_poses[i][0], after.object_poses[i][1]};
    if (name == after.goal_object) r.goal = m;
    if (name == pushed) {
      r.pushed_to_target_m = std::hypot(m.to_x - target_x, m.to_y - target_y);
      r.pushed_inside = r.pushed_to_target_m <= target_radius_m;
    }
    if (m.distance_m() <= kMovedM) continue;
    r.moved.push_back(m);
    if (name != pushed && name != after.goal_object) r.others.push_back(m);
  }
  std::sort(r.others.begin(), r.others.end(),
            [](const ObjectMove& a, const ObjectMove& b) { return a.distance_m() > b.distance_m(); });
  return r;
}

std::string changeLine(const ChangeReport& r) {
  std::string out;
  if (!r.pushed.empty() && r.pushed_to_target_m >= 0)
    out = fmt::format("{}: ended {:.2f} m from its target ({})", r.pushed, r.pushed_to_target_m,
                      r.pushed_inside ? "inside" : fmt::format("OUTSIDE the {:.2f} m disc", r.target_radius_m));
  else
    out = r.action;
  const double g = r.goal.distance_m();
  out += g > kMovedM ? fmt::format("; GOAL MOVED {:.2f} m", g) : std::string("; goal still");
  if (r.others.empty()) {
    out += "; nothing else moved";
  } else {
    out += "; also moved:";
    for (const ObjectMove& m : r.others) out += fmt::format(" {} {:.2f} m", m.name, m.distance_m());
  }
  return out;
}

}  // namespace grtc::console
