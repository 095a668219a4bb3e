// What an action changed in the world, for the operator: where the pushed
// object ended against its target disc, how far the goal moved, and every
// other object that moved more than kMovedM. Computed from the world state
// when the action was sent and the latest one; the console shows it in the
// status area and on the map (old positions dimmed) until the next action.
#pragma once

#include <optional>
#include <string>
#include <vector>

#include "grtc_msgs/world_state_t.hpp"

namespace grtc::console {

/// Objects that moved less than this are not reported (1 cm: the issue's
/// threshold; execution noise on a real robot is a few mm).
inline constexpr double kMovedM = 0.01;

struct ObjectMove {
  std::string name;
  double from_x = 0, from_y = 0, to_x = 0, to_y = 0;
  double distance_m() const;
};

struct ChangeReport {
  std::string action;             ///< "push obj_3 to (1.480, -0.150)" or "reach the goal"
  std::string pushed;             ///< the pushed object ("" for a reach)
  double target_x = 0, target_y = 0, target_radius_m = 0;
  double pushed_to_target_m = -1; ///< the pushed object's centre to the target centre (-1: no push)
  bool pushed_inside = false;     ///< within the target disc
  ObjectMove goal;                ///< the goal object's move (distance 0 if it stayed)
  std::vector<ObjectMove> others; ///< every other object that moved more than kMovedM, largest first
  std::vector<ObjectMove> moved;  ///< every object that moved more than kMovedM (the pushed one and the goal too)
};

/// The report of an action sent at `before` that led to `after` (same
/// scene, objects matched by name). `pushed` empty for a reach.
ChangeReport changeReport(const grtc_msgs::world_state_t& before, const grtc_msgs::world_state_t& after,
                          const std::string& action, const std::string& pushed, double target_x, double target_y,
                          double target_radius_m);

/// One status line: "push obj_3: ended 0.04 m from its target (inside); GOAL MOVED 0.03 m; also moved: obj_1
/// 0.06 m, obj_5 0.17 m" ("goal still" when it did not move).
std::string changeLine(const ChangeReport& r);

}  // namespace grtc::console
