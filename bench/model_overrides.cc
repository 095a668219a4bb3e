#include "model_overrides.h"

#include <fmt/format.h>

#include <regex>

#include "grtc/common/errors.h"

namespace grtc::bench {
namespace {

struct Span {
  size_t begin, end;  // [begin, end) of a self-closed element
};

Span findElement(const std::string& xml, const std::string& opening, size_t from, const std::string& label) {
  const size_t begin = xml.find(opening, from);
  const size_t end = begin == std::string::npos ? begin : xml.find("/>", begin);
  if (end == std::string::npos)
    throw InputError(fmt::format("scene {}: no '{}.../>' element to rewrite", label, opening));
  return {begin, end + 2};
}

void replaceElement(std::string& xml, const std::string& opening, const std::string& element, size_t from,
                    const std::string& label) {
  const Span s = findElement(xml, opening, from, label);
  xml.replace(s.begin, s.end - s.begin, element);
}

std::string velocityServo(const char* name, const char* joint, double kv, double limit) {
  return fmt::format(
      R"(<velocity name="{}" joint="{}" kv="{}" ctrllimited="true" ctrlrange="-0.2 0.2" )"
      R"(forcelimited="true" forcerange="{} {}"/>)",
      name, joint, kv, -limit, limit);
}

void applyServo(std::string& xml, const RobotServo& s, const std::string& label) {
  const size_t robot = xml.find(R"(<body name="robot")");
  if (robot == std::string::npos) throw InputError(fmt::format("scene {}: no body 'robot'", label));
  // Only the yaw inertia matters: the base has no roll or pitch joints.
  replaceElement(xml, "<inertial",
                 fmt::format(R"(<inertial pos="0 0 0.3" mass="{}" diaginertia="{} {} {}"/>)", s.mass_kg,
                             s.yaw_inertia, s.yaw_inertia, s.yaw_inertia),
                 robot, label);
  replaceElement(xml, R"(<velocity name="robot_vx")",
                 velocityServo("robot_vx", "robot_x", s.kv_linear, s.force_limit_n), 0, label);
  replaceElement(xml, R"(<velocity name="robot_vy")",
                 velocityServo("robot_vy", "robot_y", s.kv_linear, s.force_limit_n), 0, label);
  replaceElement(xml, R"(<velocity name="robot_wz")",
                 velocityServo("robot_wz", "robot_yaw", s.kv_yaw, s.torque_limit_nm), 0, label);
}

// Sets attribute `name` of the attribute list `attrs`, replacing any old value.
void setAttribute(std::string& attrs, const std::string& name, const std::string& value) {
  attrs = std::regex_replace(attrs, std::regex("\\s*" + name + R"(="[^"]*")"), "");
  attrs += " " + name + "=\"" + value + "\"";
}

// Rewrites <option .../> with our attributes and flag.
void applyOption(std::string& xml, const ModelOverrides& o, const std::string& label) {
  const Span s = findElement(xml, "<option", 0, label);
  std::string attrs = xml.substr(s.begin + 7, s.end - 2 - (s.begin + 7));
  if (o.cone) setAttribute(attrs, "cone", *o.cone);
  if (o.solver) setAttribute(attrs, "solver", *o.solver);
  std::string element = "<option" + attrs;
  if (o.multiccd) element += fmt::format(R"(><flag multiccd="{}"/></option>)", *o.multiccd ? "enable" : "disable");
  else element += "/>";
  xml.replace(s.begin, s.end - s.begin, element);
}

}  // namespace

std::string withOverrides(const std::string& mjcf, const ModelOverrides& o, const std::string& label) {
  std::string xml = mjcf;
  if (o.servo) applyServo(xml, *o.servo, label);
  if (o.cone || o.solver || o.multiccd) applyOption(xml, o, label);
  return xml;
}

}  // namespace grtc::bench
