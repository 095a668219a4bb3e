#include "grtc/sim/plane_cylinder.h"

#include <cmath>
#include <mutex>

namespace grtc::sim {
namespace {

/// Appends a contact at `point` (on the cylinder) with plane normal `n` and
/// signed distance `dist`; MuJoCo puts the contact midway between surfaces.
void addContact(mjContact& c, const mjtNum point[3], const mjtNum n[3], mjtNum dist) {
  c.dist = dist;
  mju_addScl3(c.pos, point, n, -0.5 * dist);
  mju_copy3(c.frame, n);
  mju_zero3(c.frame + 3);  // MuJoCo completes the tangent frame from the normal
}

}  // namespace

int planeCylinderContacts(const mjModel* m, const mjData* d, mjContact* con, int g1, int g2,
                          mjtNum margin) {
  const mjtNum* plane_pos = d->geom_xpos + 3 * g1;
  const mjtNum* plane_mat = d->geom_xmat + 9 * g1;
  const mjtNum* pos = d->geom_xpos + 3 * g2;
  const mjtNum* mat = d->geom_xmat + 9 * g2;
  const mjtNum radius = m->geom_size[3 * g2], half_height = m->geom_size[3 * g2 + 1];

  // Rotation matrices are row-major: column k is the frame's k-th axis.
  const mjtNum normal[3] = {plane_mat[2], plane_mat[5], plane_mat[8]};
  mjtNum axis[3] = {mat[2], mat[5], mat[8]};
  mjtNum axis_dot = mju_dot3(normal, axis);
  if (axis_dot > 0) {  // make the axis point towards the plane: +axis is the near cap
    mju_scl3(axis, axis, -1);
    axis_dot = -axis_dot;
  }

  // Towards the plane within the cap: minus the normal's part across the axis.
  mjtNum down[3];
  mju_scl3(down, axis, axis_dot);
  mju_subFrom3(down, normal);
  const mjtNum across = mju_norm3(down);  // sin(tilt)
  if (across > kUprightTiltRad) {
    mju_scl3(down, down, 1.0 / across);
  } else {
    // Upright: any rim point is lowest. Take the plane's x axis, made
    // perpendicular to the cylinder axis, so the layout ignores the yaw.
    const mjtNum plane_x[3] = {plane_mat[0], plane_mat[3], plane_mat[6]};
    mju_addScl3(down, plane_x, axis, -mju_dot3(plane_x, axis));
    mju_normalize3(down);
  }
  mjtNum rim[3];
  mju_scl3(rim, down, radius);
  const mjtNum rim_dot = mju_dot3(rim, normal);  // <= 0

  mjtNum rel[3];
  mju_sub3(rel, pos, plane_pos);
  const mjtNum centre_dist = mju_dot3(rel, normal);
  const mjtNum cap_dot = axis_dot * half_height;
  mjtNum cap[3];
  mju_scl3(cap, axis, half_height);

  int count = 0;
  mjtNum point[3];
  // Lowest point of the near cap: when it is out of reach, nothing is.
  const mjtNum lowest = centre_dist + cap_dot + rim_dot;
  if (lowest > margin) return 0;
  mju_add3(point, pos, cap);
  mju_addTo3(point, rim);
  addContact(con[count++], point, normal, lowest);

  // Lowest point of the far cap (a cylinder lying on its side).
  const mjtNum far = centre_dist - cap_dot + rim_dot;
  if (far <= margin) {
    mju_sub3(point, pos, cap);
    mju_addTo3(point, rim);
    addContact(con[count++], point, normal, far);
  }

  // Two more rim points of the near cap, at +-120 degrees from the lowest.
  const mjtNum side_dist = centre_dist + cap_dot - 0.5 * rim_dot;
  if (side_dist <= margin) {
    mjtNum side[3];
    mju_cross(side, rim, axis);
    mju_normalize3(side);
    mju_scl3(side, side, radius * std::sqrt(3.0) / 2.0);
    for (double sign : {1.0, -1.0}) {
      mju_add3(point, pos, cap);
      mju_addToScl3(point, rim, -0.5);
      mju_addToScl3(point, side, sign);
      addContact(con[count++], point, normal, side_dist);
    }
  }
  return count;
}

namespace {

std::mutex table_mutex;
mjfCollision mujoco_plane_cylinder = nullptr;  ///< MuJoCo's own, kept to switch back
PlaneCylinderFunction chosen = PlaneCylinderFunction::kGrtc;

void setLocked(PlaneCylinderFunction which) {
  mjfCollision& slot = mjCOLLISIONFUNC[mjGEOM_PLANE][mjGEOM_CYLINDER];
  if (!mujoco_plane_cylinder) mujoco_plane_cylinder = slot;
  const mjfCollision want = which == PlaneCylinderFunction::kGrtc ? planeCylinderContacts : mujoco_plane_cylinder;
  if (slot != want) slot = want;  // worlds on other threads may be reading it
  chosen = which;
}

}  // namespace

void installPlaneCylinderContacts() {
  std::lock_guard lock(table_mutex);
  setLocked(chosen);
}

void usePlaneCylinderFunction(PlaneCylinderFunction which) {
  std::lock_guard lock(table_mutex);
  setLocked(which);
}

PlaneCylinderFunction planeCylinderFunction() {
  std::lock_guard lock(table_mutex);
  return chosen;
}

}  // namespace grtc::sim
