#include "support/test_scenes.h"

namespace grtc::test {

sim::SceneSpec easyReachSpec(double distance_m) {
  sim::SceneSpec spec;
  spec.model_name = "easy_reach";
  const Pose2 g = sim::gripperPoseForBase(spec.robot_base);
  spec.objects.push_back(sim::cylinderAt("goal", g.x + distance_m, g.y));
  spec.objects.push_back(sim::cylinderAt("side", 1.55, 0.17));
  spec.goal_name = "goal";
  return spec;
}

sim::SceneSpec singleObjectSpec() {
  sim::SceneSpec spec = easyReachSpec();
  spec.objects.push_back(sim::cylinderAt("mid", 1.45, -0.2));
  return spec;
}

std::shared_ptr<const sim::Scene> load(const sim::SceneSpec& spec) {
  return sim::Scene::loadString(sim::toMjcf(spec), spec.model_name);
}

}  // namespace grtc::test
