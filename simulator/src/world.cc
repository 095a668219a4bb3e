#include "grtc/sim/world.h"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <stdexcept>
#include <vector>

namespace grtc::sim {

std::string_view violationName(Violation v) {
  switch (v) {
    case Violation::kNone: return "none";
    case Violation::kRobotTouchesShelf: return "robot_touches_shelf";
    case Violation::kObjectLeftShelf: return "object_left_shelf";
    case Violation::kObjectTipped: return "object_tipped";
    case Violation::kPhysicsUnstable: return "physics_unstable";
  }
  return "unknown";
}

World::World(std::shared_ptr<const Scene> scene, ValidityLimits limits)
    : scene_(std::move(scene)), limits_(limits) {
  data_ = mj_makeData(scene_->model());
  if (!data_) throw std::runtime_error("mj_makeData failed (out of memory?)");
  reset();
}

World::~World() { mj_deleteData(data_); }

void World::reset() {
  mj_resetData(model(), data_);
  mj_forward(model(), data_);
  bad_qacc_warnings_ = data_->warning[mjWARN_BADQACC].number;
}

void World::saveSnapshot(mjtNum* out) const {
  const mjModel* m = model();
  *out++ = data_->time;
  mju_copy(out, data_->qpos, m->nq), out += m->nq;
  mju_copy(out, data_->qvel, m->nv), out += m->nv;
  mju_copy(out, data_->act, m->na), out += m->na;
  mju_copy(out, data_->qacc_warmstart, m->nv), out += m->nv;
  mju_copy(out, data_->ctrl, m->nu);
}

void World::restoreSnapshot(const mjtNum* in) {
  const mjModel* m = model();
  data_->time = *in++;
  mju_copy(data_->qpos, in, m->nq), in += m->nq;
  mju_copy(data_->qvel, in, m->nv), in += m->nv;
  mju_copy(data_->act, in, m->na), in += m->na;
  mju_copy(data_->qacc_warmstart, in, m->nv), in += m->nv;
  mju_copy(data_->ctrl, in, m->nu);
}

Snapshot World::snapshot() const {
  Snapshot s(scene_->snapshotSize());
  saveSnapshot(s.data());
  return s;
}

void World::setTwist(const Twist& t) {
  mjtNum* u = data_->ctrl + scene_->robotActuatorAdr();
  u[0] = t.vx;
  u[1] = t.vy;
  u[2] = t.wz;
}

Violation World::step() {
  mj_step(model(), data_);
  ++step_count_;
  // MuJoCo resets the data when accelerations blow up; it only tells us by
  // counting a warning, so a changed counter means this state is garbage.
  const int warnings = data_->warning[mjWARN_BADQACC].number;
  if (warnings != bad_qacc_warnings_) {
    bad_qacc_warnings_ = warnings;
    return Violation::kPhysicsUnstable;
  }
  // Contacts were found at the start of the step; positions are post-step.
  if (Violation v = checkContacts(); v != Violation::kNone) return v;
  return checkPositions();
}

RolloutResult World::applyTwist(const Twist& twist, double duration_s) {
  return applyTwistUntil(twist, duration_s, nullptr);
}

RolloutResult World::applyTwistUntil(const Twist& twist, double duration_s,
                                     const std::function<bool(const World&)>& stop) {
  setTwist(twist);
  const int steps = static_cast<int>(std::lround(duration_s / model()->opt.timestep));
  RolloutResult r;
  for (int i = 0; i < steps; ++i) {
    r.violation = step();
    ++r.steps;
    if (!r.valid()) break;
    if (stop && stop(*this)) {
      r.stopped = true;
      break;
    }
  }
  // step() sees the contacts of the state before it, so the state a rollout
  // ends in is not yet checked for robot-shelf contact: check it here (one
  // mj_forward per rollout, which leaves the next step's result unchanged).
  if (r.valid() && r.steps > 0) r.violation = checkState();
  return r;
}

Violation World::checkState() {
  // mj_forward also rewrites the solver warm start, which the next step
  // starts from; keep it, so that checking a state never changes what follows.
  const int nv = model()->nv;
  warmstart_scratch_.assign(data_->qacc_warmstart, data_->qacc_warmstart + nv);
  mj_forward(model(), data_);
  mju_copy(data_->qacc_warmstart, warmstart_scratch_.data(), nv);
  if (Violation v = checkContacts(); v != Violation::kNone) return v;
  return checkPositions();
}

Violation World::checkContacts() const {
  for (int c = 0; c < data_->ncon; ++c) {
    const mjContact& con = data_->contact[c];
    const GeomRole a = scene_->geomRole(con.geom1), b = scene_->geomRole(con.geom2);
    const bool robot_static = (a == GeomRole::kRobot && b == GeomRole::kStatic) ||
                              (a == GeomRole::kStatic && b == GeomRole::kRobot);
    if (robot_static && con.dist < 0) return Violation::kRobotTouchesShelf;
  }
  return Violation::kNone;
}

Violation World::checkPositions() const {
  const auto& objects = scene_->objects();
  const ShelfInterior& shelf = scene_->shelf();
  for (size_t i = 0; i < objects.size(); ++i) {
    const mjtNum* q = data_->qpos + objects[i].qpos_adr;
    if (!std::isfinite(q[0]) || !std::isfinite(q[1]) || !std::isfinite(q[2]))
      return Violation::kPhysicsUnstable;
    if (!shelf.containsDisc(q[0], q[1], objects[i].footprint_radius_m, limits_.shelf_tolerance_m))
      return Violation::kObjectLeftShelf;
    if (objectTilt(static_cast<int>(i)) > limits_.tip_limit_rad) return Violation::kObjectTipped;
  }
  return Violation::kNone;
}

void World::setRobotPose(const Pose2& base) {
  mjtNum* q = data_->qpos + scene_->robotQposAdr();
  q[0] = base.x - scene_->robotBodyX();
  q[1] = base.y - scene_->robotBodyY();
  q[2] = base.yaw;
  mjtNum* v = data_->qvel + scene_->robotQvelAdr();
  v[0] = v[1] = v[2] = 0.0;
}

Pose2 World::robotPose() const {
  const mjtNum* q = data_->qpos + scene_->robotQposAdr();
  return {scene_->robotBodyX() + q[0], scene_->robotBodyY() + q[1], q[2]};
}

Pose2 World::gripperPose() const { return gripperPoseOf(*scene_, robotPose()); }

Pose2 World::objectPose(int index) const {
  const mjtNum* q = data_->qpos + scene_->objects()[index].qpos_adr;
  // Yaw of a free body from its quaternion (w, x, y, z).
  const double yaw = std::atan2(2.0 * (q[3] * q[6] + q[4] * q[5]), 1.0 - 2.0 * (q[5] * q[5] + q[6] * q[6]));
  return {q[0], q[1], yaw};
}

double World::objectTilt(int index) const {
  const mjtNum* q = data_->qpos + scene_->objects()[index].qpos_adr + 3;
  const double norm2 = q[0] * q[0] + q[1] * q[1] + q[2] * q[2] + q[3] * q[3];
  // World z component of the body z axis: 1 - 2 (qx^2 + qy^2) for a unit quaternion.
  const double czz = 1.0 - 2.0 * (q[1] * q[1] + q[2] * q[2]) / norm2;
  return std::acos(std::clamp(czz, -1.0, 1.0));
}

GraspStatus World::graspStatus(const GraspTolerance& tol) const {
  const mjtNum* q = data_->qpos + scene_->goal().qpos_adr;
  return graspStatusOf(*scene_, robotPose(), q[0], q[1], tol);
}

}  // namespace grtc::sim
