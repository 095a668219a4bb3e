#include "grtc/sim/scene_spec.h"

#include <fmt/format.h>

#include <cmath>

namespace grtc::sim {
namespace {

using S = ShelfDims;
using R = RobotDims;

// Collision filtering (MuJoCo: contact if contype1 & conaffinity2 or the reverse):
//   table 1/1, walls 3/3, objects 3/3, robot 2/2.
// So objects rest on the table and touch walls and the robot; the robot passes
// over the table plane but touches walls (a validity violation) and objects.
constexpr const char* kHeader = R"(<mujoco model="{name}">
  <!-- {comment} -->
  <!-- GRTC scene: conventions in docs/scenes.md. -->
  <compiler angle="radian"/>
  <option timestep="0.008" integrator="Euler" solver="Newton" cone="elliptic" iterations="30" tolerance="1e-8"/>
  <size njmax="600" nconmax="150"/>
  <custom>
    <text name="grtc_goal" data="{goal}"/>
    <numeric name="grtc_shelf_interior" data="{sx0} {sx1} {sy0} {sy1}"/>
  </custom>
  <default>
    <default class="robot">
      <geom contype="2" conaffinity="2" friction="0.4 0.005 0.0001" rgba="0.55 0.55 0.6 1"/>
    </default>
    <default class="object">
      <geom contype="3" conaffinity="3" condim="3" friction="0.4 0.005 0.0001" rgba="0.8 0.3 0.2 1"/>
    </default>
    <default class="shelf">
      <geom type="box" contype="3" conaffinity="3" rgba="0.6 0.45 0.3 1"/>
    </default>
  </default>
  <worldbody>
    <light pos="1.5 0 2.5" dir="0 0 -1"/>
    <geom name="table" type="plane" pos="{tcx} {tcy} {tz}" size="0.45 0.45 0.01" contype="1" conaffinity="1" friction="0.5 0.005 0.0001" rgba="0.9 0.9 0.85 1"/>
    <geom name="wall_back" class="shelf" pos="{bx} {tcy} {wz}" size="{wt2} {bhy} {whz}"/>
    <geom name="wall_left" class="shelf" pos="{tcx2} {ly} {wz}" size="{shx} {wt2} {whz}"/>
    <geom name="wall_right" class="shelf" pos="{tcx2} {ry} {wz}" size="{shx} {wt2} {whz}"/>
)";

constexpr const char* kRobot = R"(    <body name="robot" pos="{bx} {by} 0">
      <joint name="robot_x" type="slide" axis="1 0 0" limited="false" damping="0"/>
      <joint name="robot_y" type="slide" axis="0 1 0" limited="false" damping="0"/>
      <joint name="robot_yaw" type="hinge" axis="0 0 1" limited="false" damping="0"/>
      <inertial pos="0 0 0.3" mass="10000" diaginertia="10000 10000 10000"/>
      <geom name="base" type="box" pos="0 0 0.15" size="0.2 0.2 0.15" contype="0" conaffinity="0" rgba="0.3 0.3 0.35 1"/>
      <geom name="forearm" class="robot" type="box" pos="{gx_forearm} {gy} {gz_forearm}" size="0.16 0.04 0.04"/>
      <geom name="wrist" class="robot" type="box" pos="{gx_wrist} {gy} {gz_wrist}" size="0.05 0.045 0.045"/>
      <geom name="palm" class="robot" type="box" pos="{gx_palm} {gy} {gz}" size="0.0425 0.05 0.0375"/>
      <geom name="finger_left" class="robot" type="box" pos="{gx_finger} {gy_left} {gz}" size="0.052 0.006 0.016"/>
      <geom name="finger_right" class="robot" type="box" pos="{gx_finger} {gy_right} {gz}" size="0.052 0.006 0.016"/>
      <site name="gripper" pos="{gx} {gy} {gz}" size="0.005"/>
    </body>
)";

constexpr const char* kFooter = R"(  </worldbody>
  <actuator>
    <!-- Quasi-kinematic base (facts.md): a velocity servo per axis so stiff
         that contacts barely slow it (drift = load / kv: under 1 mm in 2 s of
         cluster pushing). The base's inertia (10 t, 1e4 kg m^2, centred on the
         yaw axis) is chosen with it, not the robot's 107 kg: with Euler the
         servo converges in one step at 10 ms (kv h / m = 1) and is stable
         below 20 ms. The force limits (kv x 0.2 m/s) never bind while driving;
         measured in BENCHMARKS.md. -->
    <velocity name="robot_vx" joint="robot_x" kv="1000000" ctrllimited="true" ctrlrange="-0.2 0.2" forcelimited="true" forcerange="-200000 200000"/>
    <velocity name="robot_vy" joint="robot_y" kv="1000000" ctrllimited="true" ctrlrange="-0.2 0.2" forcelimited="true" forcerange="-200000 200000"/>
    <velocity name="robot_wz" joint="robot_yaw" kv="1000000" ctrllimited="true" ctrlrange="-0.2 0.2" forcelimited="true" forcerange="-200000 200000"/>
  </actuator>
</mujoco>
)";

std::string objectXml(const ObjectSpec& o) {
  const double z = S::kTableTopZ + o.half_height_m;
  const std::string geom =
      o.shape == ObjectShape::kCylinder
          ? fmt::format(R"(type="cylinder" size="{} {}")", o.radius_m, o.half_height_m)
          : fmt::format(R"(type="box" size="{} {} {}")", o.half_x_m, o.half_y_m, o.half_height_m);
  return fmt::format(
      "    <body name=\"{}\" pos=\"{:.6f} {:.6f} {:.6f}\" euler=\"0 0 {:.6f}\">\n"
      "      <freejoint name=\"{}_free\"/>\n"
      "      <geom name=\"{}_geom\" class=\"object\" {} mass=\"{}\"/>\n"
      "    </body>\n",
      o.name, o.x, o.y, z, o.yaw, o.name, o.name, geom, o.mass_kg);
}

}  // namespace

ObjectSpec cylinderAt(const std::string& name, double x, double y) {
  ObjectSpec o;
  o.name = name;
  o.x = x;
  o.y = y;
  return o;
}

Pose2 gripperPoseForBase(const Pose2& base) {
  const double c = std::cos(base.yaw), s = std::sin(base.yaw);
  return {base.x + c * R::kGripperX - s * R::kGripperY, base.y + s * R::kGripperX + c * R::kGripperY,
          base.yaw};
}

Pose2 basePoseForGripper(const Pose2& gripper) {
  const double c = std::cos(gripper.yaw), s = std::sin(gripper.yaw);
  return {gripper.x - (c * R::kGripperX - s * R::kGripperY),
          gripper.y - (s * R::kGripperX + c * R::kGripperY), gripper.yaw};
}

std::string toMjcf(const SceneSpec& spec) {
  // XML forbids "--" inside a comment.
  std::string comment = spec.comment;
  for (size_t i; (i = comment.find("--")) != std::string::npos;) comment.replace(i, 2, "- -");
  const double cx = 0.5 * (S::kInteriorXMin + S::kInteriorXMax);
  const double cy = 0.5 * (S::kInteriorYMin + S::kInteriorYMax);
  const double wt2 = 0.5 * S::kWallThickness;
  const double whz = 0.5 * S::kWallHeight;
  const double wz = S::kTableTopZ + whz;
  // Side walls span the interior depth plus the back wall's thickness.
  const double side_x0 = S::kInteriorXMin, side_x1 = S::kInteriorXMax + S::kWallThickness;
  std::string xml = fmt::format(
      kHeader, fmt::arg("name", spec.model_name), fmt::arg("comment", comment),
      fmt::arg("goal", spec.goal_name), fmt::arg("sx0", S::kInteriorXMin),
      fmt::arg("sx1", S::kInteriorXMax), fmt::arg("sy0", S::kInteriorYMin),
      fmt::arg("sy1", S::kInteriorYMax), fmt::arg("tcx", cx), fmt::arg("tcy", cy),
      fmt::arg("tz", S::kTableTopZ), fmt::arg("bx", S::kInteriorXMax + wt2), fmt::arg("wt2", wt2),
      fmt::arg("bhy", 0.5 * (S::kInteriorYMax - S::kInteriorYMin) + S::kWallThickness),
      fmt::arg("whz", whz), fmt::arg("wz", wz), fmt::arg("tcx2", 0.5 * (side_x0 + side_x1)),
      fmt::arg("shx", 0.5 * (side_x1 - side_x0)), fmt::arg("ly", S::kInteriorYMax + wt2),
      fmt::arg("ry", S::kInteriorYMin - wt2));
  // Gripper parts in the base frame, laid out from the reference point G:
  // fingertips 0.059 ahead of G, finger roots (palm face) 0.045 behind it,
  // inner gap 0.0785 (finger inner faces at G.y +- 0.03925).
  const double gx = R::kGripperX, gy = R::kGripperY, gz = R::kGripperZ;
  xml += fmt::format(
      kRobot, fmt::arg("bx", spec.robot_base.x), fmt::arg("by", spec.robot_base.y),
      fmt::arg("gx", gx), fmt::arg("gy", gy), fmt::arg("gz", gz),
      fmt::arg("gx_finger", gx + 0.007), fmt::arg("gy_left", gy + 0.04525),
      fmt::arg("gy_right", gy - 0.04525), fmt::arg("gx_palm", gx - 0.0875),
      fmt::arg("gx_wrist", gx - 0.18), fmt::arg("gz_wrist", gz + 0.03),
      fmt::arg("gx_forearm", gx - 0.39), fmt::arg("gz_forearm", gz + 0.11));
  for (const auto& o : spec.objects) xml += objectXml(o);
  xml += kFooter;
  return xml;
}

}  // namespace grtc::sim
