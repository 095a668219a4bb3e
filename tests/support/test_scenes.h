// Small constructed scenes shared by the tests.
#pragma once

#include <memory>

#include "grtc/sim/scene.h"
#include "grtc/sim/scene_spec.h"

namespace grtc::test {

/// One goal cylinder straight ahead of the gripper, nothing in the way:
/// the robot reaches it by driving +x about `distance_m`.
sim::SceneSpec easyReachSpec(double distance_m = 0.25);

/// easyReachSpec plus one object in the middle of the shelf.
sim::SceneSpec singleObjectSpec();

std::shared_ptr<const sim::Scene> load(const sim::SceneSpec& spec);

}  // namespace grtc::test
