#include "grtc/sim/plan.h"

#include <fmt/format.h>

#include <cmath>
#include <fstream>
#include <nlohmann/json.hpp>
#include <numeric>

#include "grtc/common/errors.h"

namespace grtc::sim {

using nlohmann::json;

StateRecord recordState(const World& world) {
  StateRecord r;
  r.t_s = world.data()->time;
  r.robot = world.robotPose();
  for (size_t i = 0; i < world.scene().objects().size(); ++i)
    r.objects.push_back(world.objectPose(static_cast<int>(i)));
  return r;
}

Resimulation resimulate(World& world, const Snapshot& start, const Plan& plan,
                        const WorldGoalTest& goal) {
  Resimulation out;
  world.restore(start);
  out.states.push_back(recordState(world));
  out.valid = true;
  for (size_t i = 0; i < plan.controls.size(); ++i) {
    const RolloutResult r = world.applyTwist(plan.controls[i], plan.durations_s[i]);
    out.states.push_back(recordState(world));
    if (!r.valid()) {
      out.valid = false;
      out.violation = r.violation;
      out.failed_control = static_cast<int>(i);
      break;
    }
  }
  out.goal_reached = out.valid && goal(world);
  out.final_state = world.snapshot();
  return out;
}

namespace {

json poseJson(const Pose2& p) { return {{"x", p.x}, {"y", p.y}, {"yaw", p.yaw}}; }

double number(const json& j, const char* key, const std::string& where) {
  if (!j.is_object() || !j.contains(key) || !j[key].is_number())
    throw InputError(fmt::format("{}: field '{}' missing or not a number", where, key));
  const double v = j[key].get<double>();
  if (!std::isfinite(v)) throw InputError(fmt::format("{}: field '{}' is not finite", where, key));
  return v;
}

}  // namespace

void writePlanFile(const std::string& path, const PlanFileInfo& info, const Plan& plan,
                   const std::vector<StateRecord>& states,
                   const std::vector<std::string>& object_names) {
  json j;
  j["format"] = "grtc-plan";
  j["version"] = 1;
  j["scene"] = info.scene;
  j["planner"] = info.planner;
  j["seed"] = info.seed;
  j["planning_time_s"] = info.planning_time_s;
  j["timestep_s"] = info.timestep_s;
  j["controls"] = json::array();
  for (size_t i = 0; i < plan.controls.size(); ++i) {
    const Twist& t = plan.controls[i];
    j["controls"].push_back({{"vx", t.vx}, {"vy", t.vy}, {"wz", t.wz}, {"duration_s", plan.durations_s[i]}});
  }
  j["states"] = json::array();
  for (const StateRecord& s : states) {
    json objects = json::object();
    for (size_t i = 0; i < s.objects.size() && i < object_names.size(); ++i)
      objects[object_names[i]] = poseJson(s.objects[i]);
    j["states"].push_back({{"t", s.t_s}, {"robot", poseJson(s.robot)}, {"objects", objects}});
  }
  std::ofstream out(path);
  if (!out) throw InputError(fmt::format("plan file {}: cannot open for writing", path));
  out << j.dump(1) << "\n";
  if (!out) throw InputError(fmt::format("plan file {}: write failed", path));
}

Plan readPlanFile(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw InputError(fmt::format("plan file {}: cannot open", path));
  json j;
  try {
    in >> j;
  } catch (const json::exception& e) {
    throw InputError(fmt::format("plan file {}: not valid JSON ({})", path, e.what()));
  }
  if (!j.is_object() || j.value("format", "") != "grtc-plan")
    throw InputError(fmt::format("plan file {}: field 'format' is not \"grtc-plan\"", path));
  if (!j.contains("controls") || !j["controls"].is_array())
    throw InputError(fmt::format("plan file {}: field 'controls' missing or not an array", path));
  Plan plan;
  for (size_t i = 0; i < j["controls"].size(); ++i) {
    const json& c = j["controls"][i];
    const std::string where = fmt::format("plan file {}: controls[{}]", path, i);
    plan.controls.push_back({number(c, "vx", where), number(c, "vy", where), number(c, "wz", where)});
    const double d = number(c, "duration_s", where);
    if (d <= 0) throw InputError(fmt::format("{}: field 'duration_s' must be positive", where));
    plan.durations_s.push_back(d);
  }
  return plan;
}

}  // namespace grtc::sim
