// The built-in scenes and scripts `grtc-bench physics` measures with.
//
// Fixed, hand-placed layouts (no randomness) so that every run of the bench
// simulates exactly the same thing and figures compare across settings.
#pragma once

#include <string>
#include <vector>

#include "grtc/sim/scene_spec.h"
#include "grtc/sim/world.h"

namespace grtc::bench {

/// A base twist held for a duration.
struct TimedTwist {
  sim::Twist twist;
  double duration_s = 1.0;
};

/// Ten cylinders like the paper's scenes: the goal near the back
/// (x 1.66-1.76), the others spread over x 1.44-1.76.
sim::SceneSpec clutterSpec();
/// The throughput workload: forward into the clutter, sideways and turning,
/// then back out (1 s per twist, within the paper's 0.1 bounds).
std::vector<TimedTwist> clutterScript();

/// A scripted push: one scene, one twist sequence.
struct PushCase {
  std::string name;
  sim::SceneSpec spec;
  std::vector<TimedTwist> script;
};

/// 2 s pushes of a single object with the paper's approach poses: "in_hand"
/// (caught between the fingers, pushed by the palm, then turned) and "side"
/// (pushed sideways by the outer face of a finger).
std::vector<PushCase> singlePushCases();
/// 2 s pushes where a fingertip hits a single object off-centre and it slides
/// and turns: 10 lateral offsets x 3 speeds. Such contacts are the most
/// timestep-sensitive and near-chaotic (a 3 % change of the script moves one
/// outcome by millimetres), so only their spread is a fair figure.
std::vector<PushCase> glanceFamily();
/// A 2 s push of one object, held between the fingers, into four touching others.
PushCase clusterPushCase();

/// Total duration of a script, seconds.
double scriptDuration(const std::vector<TimedTwist>& script);

/// Moves the robot base straight along x so the fingertips stop 1 cm short
/// of the nearest object (keeps y and yaw), if that pose is valid; otherwise
/// leaves the start pose alone. Lets any scene file start in contact range.
void placeNearClutter(sim::World& world);

}  // namespace grtc::bench
