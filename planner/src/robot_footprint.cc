#include "grtc/planner/robot_footprint.h"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <memory>

#include "grtc/common/errors.h"

namespace grtc::planner {
namespace {

// Distance from a point given in a rectangle's own frame to that rectangle.
double distanceInRectFrame(double lx, double ly, double half_x, double half_y) {
  const double dx = std::max(std::abs(lx) - half_x, 0.0);
  const double dy = std::max(std::abs(ly) - half_y, 0.0);
  return std::hypot(dx, dy);
}

}  // namespace

double distanceToRect(const Rect2& r, double x, double y) {
  const double c = std::cos(r.yaw), s = std::sin(r.yaw);
  const double dx = x - r.cx, dy = y - r.cy;
  return distanceInRectFrame(c * dx + s * dy, -s * dx + c * dy, r.half_x, r.half_y);
}

RobotFootprint robotFootprint(const sim::Scene& scene) {
  const mjModel* m = scene.model();
  RobotFootprint fp;
  // Height band: from the lowest object bottom (the table top) to the top of
  // the tallest object, both in the start state (objects rest on the table).
  fp.band_z_min = std::numeric_limits<double>::infinity();
  double tallest = 0.0;
  for (const auto& o : scene.objects()) {
    fp.band_z_min = std::min(fp.band_z_min, m->qpos0[o.qpos_adr + 2] - o.half_height_m);
    tallest = std::max(tallest, 2.0 * o.half_height_m);
  }
  fp.band_z_max = fp.band_z_min + tallest;

  // Geom poses in the start state; the base frame is the robot body's frame
  // after its joints (World::robotPose is that frame's x, y, yaw).
  std::unique_ptr<mjData, void (*)(mjData*)> d(mj_makeData(m), mj_deleteData);
  mj_kinematics(m, d.get());
  const int rb = scene.robotBodyId();
  const mjtNum* bpos = d->xpos + 3 * rb;
  const mjtNum* bmat = d->xmat + 9 * rb;
  for (int g = 0; g < m->ngeom; ++g) {
    if (scene.geomRole(g) != sim::GeomRole::kRobot || m->geom_type[g] != mjGEOM_BOX) continue;
    const mjtNum* gmat = d->geom_xmat + 9 * g;  // row-major; column j is box axis j
    const mjtNum* size = m->geom_size + 3 * g;
    double z_half = 0.0;
    for (int j = 0; j < 3; ++j) z_half += std::abs(gmat[6 + j]) * size[j];
    const double gz = d->geom_xpos[3 * g + 2];
    if (gz + z_half < fp.band_z_min || gz - z_half > fp.band_z_max) continue;

    mjtNum rel[3] = {d->geom_xpos[3 * g] - bpos[0], d->geom_xpos[3 * g + 1] - bpos[1],
                     d->geom_xpos[3 * g + 2] - bpos[2]};
    mjtNum local[3], rot[9];
    mju_mulMatTVec(local, bmat, rel, 3, 3);
    mju_mulMatTMat(rot, bmat, gmat, 3, 3, 3);  // geom axes in the base frame
    // The rectangle's x axis: the box axis lying flattest in the plane, so a
    // box tilted about any axis still gets a well-defined yaw.
    int axis = 0;
    double best = -1.0;
    for (int j = 0; j < 3; ++j) {
      const double planar = std::hypot(rot[j], rot[3 + j]);
      if (planar > best + 1e-12) {
        best = planar;
        axis = j;
      }
    }
    Rect2 r;
    r.cx = local[0];
    r.cy = local[1];
    r.yaw = std::atan2(rot[3 + axis], rot[axis]);
    // Half sizes of the projection along the rectangle's axes (exact for a
    // box rotated about z only, a bounding rectangle otherwise).
    const double c = std::cos(r.yaw), s = std::sin(r.yaw);
    for (int j = 0; j < 3; ++j) {
      r.half_x += std::abs(c * rot[j] + s * rot[3 + j]) * size[j];
      r.half_y += std::abs(-s * rot[j] + c * rot[3 + j]) * size[j];
    }
    for (double sx : {-1.0, 1.0})
      for (double sy : {-1.0, 1.0}) {
        const double px = r.cx + c * sx * r.half_x - s * sy * r.half_y;
        const double py = r.cy + s * sx * r.half_x + c * sy * r.half_y;
        fp.reach_m = std::max(fp.reach_m, std::hypot(px, py));
      }
    fp.rects.push_back(r);
    const char* name = mj_id2name(m, mjOBJ_GEOM, g);
    fp.geoms.push_back(name ? name : fmt::format("geom {}", g));
  }
  if (fp.rects.empty())
    throw InputError(fmt::format(
        "scene {}: no robot box geom reaches the object height band z [{:.4f}, {:.4f}]",
        scene.label(), fp.band_z_min, fp.band_z_max));
  return fp;
}

std::vector<Pose2> interpolateStraight(const Pose2& from, const Pose2& to, double reach_m,
                                       double step_m, double step_rad) {
  const double dyaw = wrapAngle(to.yaw - from.yaw);
  const double travel = std::hypot(to.x - from.x, to.y - from.y);
  // A footprint point moves at most travel + |dyaw| * reach over the motion.
  const double steps = std::max((travel + std::abs(dyaw) * reach_m) / step_m,
                                std::abs(dyaw) / step_rad);
  const int n = std::max(1, static_cast<int>(std::ceil(steps)));
  std::vector<Pose2> poses;
  poses.reserve(n + 1);
  for (int i = 0; i <= n; ++i) {
    const double t = static_cast<double>(i) / n;
    poses.push_back({from.x + t * (to.x - from.x), from.y + t * (to.y - from.y),
                     wrapAngle(from.yaw + t * dyaw)});
  }
  return poses;
}

SweptVolume::SweptVolume(const RobotFootprint& fp, std::vector<Pose2> base_poses)
    : poses_(std::move(base_poses)), rects_per_pose_(static_cast<int>(fp.rects.size())) {
  rects_.reserve(poses_.size() * fp.rects.size());
  x_min_ = y_min_ = std::numeric_limits<double>::infinity();
  x_max_ = y_max_ = -std::numeric_limits<double>::infinity();
  for (const Pose2& p : poses_) {
    const double c = std::cos(p.yaw), s = std::sin(p.yaw);
    for (const Rect2& r : fp.rects) {
      WorldRect w{p.x + c * r.cx - s * r.cy, p.y + s * r.cx + c * r.cy, std::cos(p.yaw + r.yaw),
                  std::sin(p.yaw + r.yaw), r.half_x, r.half_y};
      // Bounding box of the rotated rectangle.
      const double ex = std::abs(w.cos_yaw) * w.half_x + std::abs(w.sin_yaw) * w.half_y;
      const double ey = std::abs(w.sin_yaw) * w.half_x + std::abs(w.cos_yaw) * w.half_y;
      x_min_ = std::min(x_min_, w.cx - ex);
      x_max_ = std::max(x_max_, w.cx + ex);
      y_min_ = std::min(y_min_, w.cy - ey);
      y_max_ = std::max(y_max_, w.cy + ey);
      rects_.push_back(w);
    }
  }
}

double SweptVolume::distance(const WorldRect& w, double x, double y) {
  const double dx = x - w.cx, dy = y - w.cy;
  return distanceInRectFrame(w.cos_yaw * dx + w.sin_yaw * dy, -w.sin_yaw * dx + w.cos_yaw * dy,
                             w.half_x, w.half_y);
}

int SweptVolume::firstPoseMeeting(double x, double y, double r) const {
  // Most queries (target candidates) are far from the motion: reject on the box.
  if (rects_.empty() || x + r < x_min_ || x - r > x_max_ || y + r < y_min_ || y - r > y_max_)
    return -1;
  for (size_t i = 0; i < rects_.size(); ++i)
    if (distance(rects_[i], x, y) <= r) return static_cast<int>(i) / rects_per_pose_;
  return -1;
}

double SweptVolume::distanceTo(double x, double y) const {
  double best = std::numeric_limits<double>::infinity();
  for (const WorldRect& w : rects_) best = std::min(best, distance(w, x, y));
  return best;
}

}  // namespace grtc::planner
