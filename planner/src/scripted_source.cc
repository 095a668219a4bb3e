#include "grtc/planner/scripted_source.h"

#include <fmt/format.h>

#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>

#include "grtc/common/errors.h"
#include "grtc/common/problem_limits.h"

namespace grtc::planner {

using nlohmann::json;

ScriptedSource::ScriptedSource(std::vector<HighLevelAction> actions, std::string label)
    : actions_(std::move(actions)), label_(std::move(label)) {}

ScriptedSource ScriptedSource::fromFile(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw InputError(fmt::format("action file {}: cannot open", path));
  std::stringstream text;
  text << in.rdbuf();
  if (in.bad()) throw InputError(fmt::format("action file {}: cannot read", path));
  return ScriptedSource(parse(text.str(), path), path);
}

std::vector<HighLevelAction> ScriptedSource::parse(const std::string& text, const std::string& label) {
  std::vector<HighLevelAction> actions;
  std::istringstream lines(text);
  std::string line;
  for (int number = 1; std::getline(lines, line); ++number) {
    const size_t first = line.find_first_not_of(" \t\r");
    if (first == std::string::npos || line[first] == '#') continue;
    const std::string where = fmt::format("action file {}:{}", label, number);
    json j;
    try {
      j = json::parse(line);
    } catch (const json::exception&) {
      throw InputError(fmt::format("{}: not a JSON object", where));
    }
    if (!j.is_object() || !j.contains("action") || !j["action"].is_string())
      throw InputError(fmt::format("{}: field 'action' missing or not a string", where));
    const std::string kind = j["action"];
    if (kind == "reach") {
      actions.push_back(HighLevelAction::reach());
    } else if (kind == "push") {
      if (!j.contains("object") || !j["object"].is_string())
        throw InputError(fmt::format("{}: field 'object' missing or not a string", where));
      for (const char* key : {"x", "y"})
        if (!j.contains(key) || !j[key].is_number())
          throw InputError(fmt::format("{}: field '{}' missing or not a number", where, key));
      std::optional<double> radius;  // absent: the session's d / 2
      if (j.contains("radius")) {
        if (!j["radius"].is_number())
          throw InputError(fmt::format("{}: field 'radius' not a number", where));
        radius = j["radius"].get<double>();
        if (!(*radius >= kMinTargetRadiusM && *radius <= kMaxTargetRadiusM))
          throw InputError(fmt::format("{}: field 'radius' {} m not in {}..{} m", where, *radius, kMinTargetRadiusM,
                                       kMaxTargetRadiusM));
      }
      actions.push_back(HighLevelAction::push(j["object"], j["x"], j["y"], radius));
    } else {
      throw InputError(fmt::format("{}: unknown action '{}' (push, reach)", where, kind));
    }
  }
  return actions;
}

std::optional<HighLevelAction> ScriptedSource::next(const sim::World&, const std::vector<ActionOutcome>&) {
  if (next_ >= actions_.size()) return std::nullopt;
  return actions_[next_++];
}

std::string formatActions(const std::vector<HighLevelAction>& actions) {
  std::string out;
  for (const HighLevelAction& a : actions) {
    json j = a.isReach() ? json{{"action", "reach"}}
                         : json{{"action", "push"}, {"object", a.object}, {"x", a.x}, {"y", a.y}};
    if (!a.isReach() && a.target_radius_m) j["radius"] = *a.target_radius_m;
    out += j.dump() + "\n";
  }
  return out;
}

}  // namespace grtc::planner
