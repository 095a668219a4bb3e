// Plans the bridge tests send (easy.xml: the goal straight ahead, nothing in
// the way for 0.2 m).
#pragma once

#include "grtc/planner/plan.h"

namespace grtc::test {

/// `controls` equal controls driving the base forward at `speed_mps` for `duration_s` in all.
inline planner::Plan forward(double speed_mps, double duration_s, int controls = 1) {
  planner::Plan p;
  for (int i = 0; i < controls; ++i) {
    p.controls.push_back({speed_mps, 0.0, 0.0});
    p.durations_s.push_back(duration_s / controls);
  }
  return p;
}

}  // namespace grtc::test
