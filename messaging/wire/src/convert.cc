#include "grtc/messaging/convert.h"

#include <fmt/format.h>

#include <cmath>

#include "grtc/common/errors.h"
#include "grtc/messaging/bus.h"

namespace grtc::msg {

using grtc_msgs::plan_request_t;

std::string sceneIdOf(const std::string& mjcf) {
  uint64_t h = 14695981039346656037ull;
  for (unsigned char c : mjcf) {
    h ^= c;
    h *= 1099511628211ull;
  }
  return fmt::format("{:016x}", h);
}

namespace {

int8_t kindCode(planner::SubproblemKind k) {
  switch (k) {
    case planner::SubproblemKind::kApproach: return plan_request_t::KIND_APPROACH;
    case planner::SubproblemKind::kPush: return plan_request_t::KIND_PUSH;
    case planner::SubproblemKind::kReach: return plan_request_t::KIND_REACH;
  }
  return 0;
}

}  // namespace

planner::HighLevelAction actionOf(const grtc_msgs::action_t& m) {
  if (m.kind == grtc_msgs::action_t::KIND_REACH) return planner::HighLevelAction::reach();
  return planner::HighLevelAction::push(m.object, m.target_x, m.target_y, m.target_radius);
}

grtc_msgs::action_t actionMessageOf(const planner::HighLevelAction& a, double default_radius_m) {
  grtc_msgs::action_t m{};
  m.kind = a.isReach() ? grtc_msgs::action_t::KIND_REACH : grtc_msgs::action_t::KIND_PUSH;
  if (a.isReach()) return m;
  m.object = a.object;
  m.target_x = a.x;
  m.target_y = a.y;
  m.target_radius = a.target_radius_m.value_or(default_radius_m);
  return m;
}

plan_request_t requestFor(const planner::Subproblem& sub, const std::string& session_id,
                          const std::string& request_id, const std::string& worker_id, const std::string& scene_id,
                          int64_t start_state_id) {
  plan_request_t m;
  m.session_id = session_id;
  m.request_id = request_id;
  m.worker_id = worker_id;
  m.kind = kindCode(sub.kind);
  m.action_index = sub.action_index;
  m.object = sub.action.isReach() ? "" : sub.action.object;
  m.target_x = sub.action.x;
  m.target_y = sub.action.y;
  m.target_radius = sub.target_radius_m;
  m.scene_id = scene_id;
  m.start_state_id = start_state_id;
  m.start_size = static_cast<int32_t>(sub.start.size());
  m.start.assign(sub.start.begin(), sub.start.end());
  const planner::RtcConfig& c = sub.config;
  m.planner = c.planner == planner::PlannerKind::kRrt ? plan_request_t::PLANNER_RRT : plan_request_t::PLANNER_KPIECE;
  m.seed = c.seed;
  m.time_limit_s = c.time_limit_s;
  m.control_duration_s = c.control_duration_s;
  m.max_linear_mps = c.bounds.linear_mps;
  m.max_angular_rps = c.bounds.angular_rps;
  m.goal_bias = c.goal_bias;
  m.try_direct = c.try_direct;
  return m;
}

planner::Subproblem subproblemOf(const plan_request_t& m, const sim::Scene& scene) {
  planner::Subproblem sub;
  switch (m.kind) {
    case plan_request_t::KIND_APPROACH: sub.kind = planner::SubproblemKind::kApproach; break;
    case plan_request_t::KIND_PUSH: sub.kind = planner::SubproblemKind::kPush; break;
    case plan_request_t::KIND_REACH: sub.kind = planner::SubproblemKind::kReach; break;
    default: throw InputError(fmt::format("plan request {}: kind {} unknown", m.request_id, m.kind));
  }
  if (m.start_size != scene.snapshotSize())
    throw InputError(fmt::format("plan request {}: start_size {} but scene {} needs {}", m.request_id, m.start_size,
                                 scene.label(), scene.snapshotSize()));
  if (sub.kind != planner::SubproblemKind::kReach) {
    const int object = scene.objectIndex(m.object);
    if (object < 0 || object == scene.goalIndex())
      throw InputError(fmt::format("plan request {}: object '{}' is not a movable object of the scene", m.request_id,
                                   m.object));
    sub.action = planner::HighLevelAction::push(m.object, m.target_x, m.target_y);
  }
  sub.action_index = m.action_index;
  sub.target_radius_m = m.target_radius;
  sub.start.assign(m.start.begin(), m.start.end());
  planner::RtcConfig& c = sub.config;
  c.planner = m.planner == plan_request_t::PLANNER_RRT ? planner::PlannerKind::kRrt : planner::PlannerKind::kKpiece;
  c.seed = static_cast<unsigned>(m.seed);
  c.time_limit_s = m.time_limit_s;
  c.control_duration_s = m.control_duration_s;
  c.bounds = {m.max_linear_mps, m.max_angular_rps};
  c.goal_bias = m.goal_bias;
  c.try_direct = m.try_direct;
  return sub;
}

planner::ExecutionMargins marginsOf(const grtc_msgs::margined_plan_request_t& m) {
  return {m.shelf_clearance_m, m.grasp_depth_margin_m, m.grasp_lateral_margin_m};
}

grtc_msgs::margined_plan_request_t marginedRequestFor(const plan_request_t& req,
                                                      const planner::ExecutionMargins& margins) {
  grtc_msgs::margined_plan_request_t m;
  m.request = req;
  m.shelf_clearance_m = margins.shelf_clearance_m;
  m.grasp_depth_margin_m = margins.grasp_depth_margin_m;
  m.grasp_lateral_margin_m = margins.grasp_lateral_margin_m;
  return m;
}

grtc_msgs::plan_result_t resultMessageFor(const planner::PlanResult& r, const plan_request_t& req,
                                          const std::string& worker_id) {
  grtc_msgs::plan_result_t m;
  m.session_id = req.session_id;
  m.request_id = req.request_id;
  m.worker_id = worker_id;
  m.success = r.success;
  m.exact = r.exact;
  m.verified = r.verified;
  m.direct = r.direct;
  m.failure_reason = r.failure_reason;
  m.planning_time_s = r.planning_time_s;
  m.seed = req.seed;
  m.propagations = r.stats.propagations;
  m.valid_propagations = r.stats.valid_propagations;
  m.physics_steps = r.stats.physics_steps;
  m.tree_vertices = static_cast<int32_t>(r.stats.tree_vertices);
  m.closest_goal_distance = r.stats.closest_goal_distance;
  putPlan(r.plan, m);
  if (r.success) m.final_state.assign(r.resim.final_state.begin(), r.resim.final_state.end());
  m.final_size = static_cast<int32_t>(m.final_state.size());
  return m;
}

planner::PlanResult resultOf(const grtc_msgs::plan_result_t& m) {
  planner::PlanResult r;
  r.success = m.success;
  r.exact = m.exact;
  r.verified = m.verified;
  r.direct = m.direct;
  r.failure_reason = m.failure_reason;
  r.planning_time_s = m.planning_time_s;
  r.plan = takePlan(m);
  r.stats.propagations = m.propagations;
  r.stats.valid_propagations = m.valid_propagations;
  r.stats.physics_steps = m.physics_steps;
  r.stats.tree_vertices = static_cast<unsigned>(m.tree_vertices);
  r.stats.closest_goal_distance = m.closest_goal_distance;
  return r;
}

grtc_msgs::world_state_t worldStateOf(const sim::World& world, const std::string& scene_id, int64_t state_id,
                                      const std::string& source) {
  grtc_msgs::world_state_t m;
  const sim::Scene& scene = world.scene();
  m.scene_id = scene_id;
  m.state_id = state_id;
  m.sim_time_s = world.data()->time;
  m.source = source;
  const sim::Snapshot snap = world.snapshot();
  m.snapshot_size = static_cast<int32_t>(snap.size());
  m.snapshot.assign(snap.begin(), snap.end());
  const Pose2 robot = world.robotPose(), gripper = world.gripperPose();
  m.robot_pose[0] = robot.x, m.robot_pose[1] = robot.y, m.robot_pose[2] = robot.yaw;
  m.gripper_pose[0] = gripper.x, m.gripper_pose[1] = gripper.y, m.gripper_pose[2] = gripper.yaw;
  m.num_objects = static_cast<int32_t>(scene.objects().size());
  for (int i = 0; i < m.num_objects; ++i) {
    m.object_names.push_back(scene.objects()[i].name);
    const Pose2 p = world.objectPose(i);
    m.object_poses.push_back({p.x, p.y, p.yaw});
  }
  m.goal_object = scene.goal().name;
  m.goal_grasped = world.goalReached();
  m.violation = "";
  return m;
}

sim::Snapshot snapshotOf(const grtc_msgs::world_state_t& m, const sim::Scene& scene) {
  if (m.snapshot_size != scene.snapshotSize())
    throw InputError(fmt::format("world state {}: snapshot_size {} but scene {} needs {}", m.state_id,
                                 m.snapshot_size, scene.label(), scene.snapshotSize()));
  return sim::Snapshot(m.snapshot.begin(), m.snapshot.end());
}

grtc_msgs::exec_status_t refusalOf(const grtc_msgs::exec_request_t& req, const std::string& reason,
                                   int64_t current_state_id) {
  grtc_msgs::exec_status_t s;
  s.session_id = req.session_id;
  s.exec_id = req.exec_id;
  s.state = grtc_msgs::exec_status_t::STATE_REFUSED;
  s.reason = reason;
  s.controls_done = 0;
  s.controls_total = req.num_controls;
  s.result_state_id = current_state_id;
  return s;
}

grtc_msgs::observed_state_t observedStateOf(const sim::World& world, const std::string& scene_id,
                                            int64_t observed_utime) {
  grtc_msgs::observed_state_t m;
  m.scene_id = scene_id;
  m.based_on_state_id = 0;
  m.observation_id = 0;
  m.observed_utime = observed_utime;
  const Pose2 robot = world.robotPose();
  m.robot_pose[0] = robot.x, m.robot_pose[1] = robot.y, m.robot_pose[2] = robot.yaw;
  const auto& objects = world.scene().objects();
  m.num_objects = static_cast<int32_t>(objects.size());
  for (const sim::MovableObject& o : objects) {
    m.object_names.push_back(o.name);
    const mjtNum* q = world.data()->qpos + o.qpos_adr;
    m.object_poses.emplace_back(q, q + 7);
  }
  return m;
}

void applyObserved(const grtc_msgs::observed_state_t& m, sim::World& world) {
  const sim::Scene& scene = world.scene();
  const auto& objects = scene.objects();
  if (m.num_objects != static_cast<int32_t>(objects.size()) || m.object_names.size() != objects.size() ||
      m.object_poses.size() != objects.size())
    throw InputError(fmt::format("observation {}: {} objects, scene {} has {}", m.observation_id, m.num_objects,
                                 scene.label(), objects.size()));
  std::vector<bool> seen(objects.size(), false);
  mjData* d = world.data();
  for (size_t i = 0; i < m.object_names.size(); ++i) {
    const int index = scene.objectIndex(m.object_names[i]);
    if (index < 0)
      throw InputError(fmt::format("observation {}: object_names: '{}' is not an object of scene {}", m.observation_id,
                                   m.object_names[i], scene.label()));
    if (seen[index])
      throw InputError(fmt::format("observation {}: object_names: '{}' twice", m.observation_id, m.object_names[i]));
    seen[index] = true;
    const auto& pose = m.object_poses[i];
    if (pose.size() != 7) throw InputError(fmt::format("observation {}: object_poses[{}] has {} numbers, not 7",
                                                      m.observation_id, i, pose.size()));
    mjtNum* q = d->qpos + objects[index].qpos_adr;
    const double norm = std::sqrt(pose[3] * pose[3] + pose[4] * pose[4] + pose[5] * pose[5] + pose[6] * pose[6]);
    for (int k = 0; k < 3; ++k) q[k] = pose[k];
    for (int k = 3; k < 7; ++k) q[k] = pose[k] / norm;
    // An object standing on the table, as measured, carries a little tilt
    // (and a cylinder a meaningless yaw): project it onto its resting pose.
    // MuJoCo 2.2's plane-cylinder test loses every contact of a yawed, almost
    // exactly upright cylinder, which then falls through the table
    // (docs/real_world.md); an unrotated upright one is safe.
    constexpr double kRestingTiltRad = 0.01;
    if (world.objectTilt(index) < kRestingTiltRad) {
      const double yaw = objects[index].shape == sim::ObjectShape::kCylinder
                             ? 0.0
                             : std::atan2(2.0 * (q[3] * q[6] + q[4] * q[5]), 1.0 - 2.0 * (q[5] * q[5] + q[6] * q[6]));
      q[3] = std::cos(0.5 * yaw), q[4] = 0.0, q[5] = 0.0, q[6] = std::sin(0.5 * yaw);
    }
  }
  world.setRobotPose({m.robot_pose[0], m.robot_pose[1], m.robot_pose[2]});
  const mjModel* model = world.model();
  mju_zero(d->qvel, model->nv);
  mju_zero(d->qacc_warmstart, model->nv);
  mju_zero(d->ctrl, model->nu);
  if (model->na > 0) mju_zero(d->act, model->na);
  mj_forward(model, d);
}

}  // namespace grtc::msg
