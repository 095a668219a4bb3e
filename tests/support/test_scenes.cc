#include "support/test_scenes.h"

namespace grtc::test {

sim::ObjectSpec cylinder(const std::string& name, double x, double y) {
  sim::ObjectSpec o;
  o.name = name;
  o.x = x;
  o.y = y;
  return o;
}

sim::SceneSpec easyReachSpec(double distance_m) {
  sim::SceneSpec spec;
  spec.model_name = "easy_reach";
  const Pose2 g = sim::gripperPoseForBase(spec.robot_base);
  spec.objects.push_back(cylinder("goal", g.x + distance_m, g.y));
  spec.objects.push_back(cylinder("side", 1.55, 0.17));
  spec.goal_name = "goal";
  return spec;
}

sim::SceneSpec singleObjectSpec() {
  sim::SceneSpec spec = easyReachSpec();
  spec.objects.push_back(cylinder("mid", 1.45, -0.2));
  return spec;
}

std::shared_ptr<const sim::Scene> load(const sim::SceneSpec& spec) {
  return sim::Scene::loadString(sim::toMjcf(spec), spec.model_name);
}

}  // namespace grtc::test
