// Reading a plan file's states for drawing (scene_render.h). Only "states" is
// read; controls are the planner's business.
#include <fmt/format.h>

#include <cmath>
#include <fstream>
#include <nlohmann/json.hpp>

#include "grtc/common/errors.h"
#include "grtc/sim/scene_render.h"

namespace grtc::sim {
namespace {

using nlohmann::json;

class PlanReader {
 public:
  explicit PlanReader(std::string path) : path_(std::move(path)) {}

  [[noreturn]] void fail(const std::string& field, const std::string& problem) const {
    throw InputError(fmt::format("plan {}: field '{}': {}", path_, field, problem));
  }

  const json& member(const json& obj, const std::string& key, const std::string& field) const {
    const auto it = obj.find(key);
    if (it == obj.end()) fail(field, "missing");
    return *it;
  }

  double finite(const json& obj, const std::string& key, const std::string& prefix) const {
    const std::string field = prefix + "." + key;
    const json& v = member(obj, key, field);
    if (!v.is_number()) fail(field, fmt::format("expected a number, got {}", v.dump()));
    const double d = v.get<double>();
    if (!std::isfinite(d)) fail(field, "not finite");
    return d;
  }

  Pose2 pose(const json& obj, const std::string& field) const {
    if (!obj.is_object()) fail(field, "expected an object {\"x\", \"y\", \"yaw\"}");
    return {finite(obj, "x", field), finite(obj, "y", field), finite(obj, "yaw", field)};
  }

 private:
  std::string path_;
};

json parseFile(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw InputError(fmt::format("plan {}: cannot open file", path));
  try {
    return json::parse(in);
  } catch (const json::parse_error& e) {
    throw InputError(fmt::format("plan {}: invalid JSON at byte {}", path, e.byte));
  }
}

}  // namespace

std::vector<PathState> readPlanPath(const std::string& plan_path, const Scene& scene) {
  const json doc = parseFile(plan_path);
  const PlanReader r(plan_path);
  if (!doc.is_object()) r.fail("(top level)", "expected a JSON object");
  const json& format = r.member(doc, "format", "format");
  if (format != "grtc-plan") r.fail("format", fmt::format("expected \"grtc-plan\", got {}", format.dump()));
  const json& version = r.member(doc, "version", "version");
  if (version != 1) r.fail("version", fmt::format("expected 1, got {}", version.dump()));
  const json& states = r.member(doc, "states", "states");
  if (!states.is_array() || states.empty()) r.fail("states", "expected a non-empty array");

  std::vector<PathState> path;
  for (size_t i = 0; i < states.size(); ++i) {
    const std::string at = fmt::format("states[{}]", i);
    const json& s = states[i];
    if (!s.is_object()) r.fail(at, "expected an object");
    PathState ps;
    ps.robot = r.pose(r.member(s, "robot", at + ".robot"), at + ".robot");
    const json& objects = r.member(s, "objects", at + ".objects");
    if (!objects.is_object()) r.fail(at + ".objects", "expected an object keyed by object name");
    for (const auto& [name, value] : objects.items())
      if (scene.objectIndex(name) < 0)
        r.fail(at + ".objects." + name, fmt::format("scene {} has no such object", scene.label()));
    for (const MovableObject& o : scene.objects()) {
      const std::string field = at + ".objects." + o.name;
      ps.objects.push_back(r.pose(r.member(objects, o.name, field), field));
    }
    path.push_back(std::move(ps));
  }
  return path;
}

}  // namespace grtc::sim
