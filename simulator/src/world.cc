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
    case Violation::kRobotNearShelf: return "robot_near_shelf";
  }
  return "unknown";
}

World::World(std::shared_ptr<const Scene> scene, ValidityLimits limits)
    : scene_(std::move(scene)), limits_(limits) {
  data_ = mj_makeData(scene_->model());
  if (!data_) throw std::runtime_error("mj_makeData failed (out of memory?)");
  for (int g = 0; g < model()->ngeom; ++g) {
    if (model()->geom_type[g] != mjGEOM_BOX) continue;
    if (scene_->geomRole(g) == GeomRole::kRobot) robot_boxes_.push_back(g);
    if (scene_->geomRole(g) == GeomRole::kStatic) static_boxes_.push_back(g);
  }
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
  // Contacts (and the geom poses the clearance rule reads) are of the start
  // of the step; positions are post-step.
  if (Violation v = checkContacts(); v != Violation::kNone) return v;
  if (Violation v = checkClearance(); v != Violation::kNone) return v;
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
  if (Violation v = checkClearance(); v != Violation::kNone) return v;
  return checkPositions();
}

std::vector<std::string> World::staticGeomsTouched() const {
  std::vector<std::string> names;
  for (int c = 0; c < data_->ncon; ++c) {
    const mjContact& con = data_->contact[c];
    const GeomRole a = scene_->geomRole(con.geom1), b = scene_->geomRole(con.geom2);
    if (con.dist >= 0) continue;
    int fixed = -1;
    if (a == GeomRole::kRobot && b == GeomRole::kStatic) fixed = con.geom2;
    if (a == GeomRole::kStatic && b == GeomRole::kRobot) fixed = con.geom1;
    if (fixed < 0) continue;
    const char* n = mj_id2name(model(), mjOBJ_GEOM, fixed);
    const std::string name = n && *n ? n : "shelf";
    if (std::find(names.begin(), names.end(), name) == names.end()) names.push_back(name);
  }
  return names;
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

namespace {

/// An oriented box: centre, axes (world frame), half extents.
struct Obb {
  double c[3];
  double axis[3][3];  ///< axis[k] is the box's k-th local axis in the world
  double half[3];
};

Obb obbOf(const mjModel* m, const mjData* d, int g, double grow) {
  Obb b;
  for (int k = 0; k < 3; ++k) {
    b.c[k] = d->geom_xpos[3 * g + k];
    b.half[k] = m->geom_size[3 * g + k] + grow;
    // geom_xmat is row-major; its columns are the local axes.
    for (int r = 0; r < 3; ++r) b.axis[k][r] = d->geom_xmat[9 * g + 3 * r + k];
  }
  return b;
}

double dot3(const double* a, const double* b) { return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]; }

/// Separating-axis test of two boxes (the 15 axes of Gottschalk et al.).
bool overlaps(const Obb& a, const Obb& b) {
  double r[3][3], abs_r[3][3];
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) {
      r[i][j] = dot3(a.axis[i], b.axis[j]);
      abs_r[i][j] = std::abs(r[i][j]) + 1e-9;  // parallel edges give a zero cross product
    }
  const double d[3] = {b.c[0] - a.c[0], b.c[1] - a.c[1], b.c[2] - a.c[2]};
  double t[3];
  for (int i = 0; i < 3; ++i) t[i] = dot3(d, a.axis[i]);
  for (int i = 0; i < 3; ++i)
    if (std::abs(t[i]) > a.half[i] + b.half[0] * abs_r[i][0] + b.half[1] * abs_r[i][1] + b.half[2] * abs_r[i][2])
      return false;
  for (int j = 0; j < 3; ++j)
    if (std::abs(t[0] * r[0][j] + t[1] * r[1][j] + t[2] * r[2][j]) >
        a.half[0] * abs_r[0][j] + a.half[1] * abs_r[1][j] + a.half[2] * abs_r[2][j] + b.half[j])
      return false;
  for (int i = 0; i < 3; ++i) {
    const int i1 = (i + 1) % 3, i2 = (i + 2) % 3;
    for (int j = 0; j < 3; ++j) {
      const int j1 = (j + 1) % 3, j2 = (j + 2) % 3;
      const double ra = a.half[i1] * abs_r[i2][j] + a.half[i2] * abs_r[i1][j];
      const double rb = b.half[j1] * abs_r[i][j2] + b.half[j2] * abs_r[i][j1];
      if (std::abs(t[i2] * r[i1][j] - t[i1] * r[i2][j]) > ra + rb) return false;
    }
  }
  return true;
}

}  // namespace

Violation World::checkClearance() const {
  const double clearance = limits_.shelf_clearance_m;
  if (clearance <= 0) return Violation::kNone;
  // Each wall grown by the clearance (a box, so a little more than the
  // clearance at its edges: conservative) must not meet any robot box.
  for (int s : static_boxes_) {
    const Obb wall = obbOf(model(), data_, s, clearance);
    for (int g : robot_boxes_)
      if (overlaps(obbOf(model(), data_, g, 0.0), wall)) return Violation::kRobotNearShelf;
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
