#include "grtc/sim/scene.h"

#include <fmt/format.h>

#include <cmath>
#include <cstring>
#include <fstream>
#include <memory>
#include <mutex>

#include "grtc/common/errors.h"
#include "grtc/sim/mujoco_guard.h"
#include "grtc/sim/plane_cylinder.h"

namespace grtc::sim {
namespace {

void checkReadable(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputError(fmt::format("scene {}: cannot open file ({})", path, std::strerror(errno)));
}

std::string oneLine(std::string msg) {
  for (char& c : msg)
    if (c == '\n') c = ' ';
  return msg;
}

// MuJoCo 2.2 only loads XML from a path or a virtual file system.
mjModel* compileXml(const std::string& xml, const std::string& label) {
  auto vfs = std::make_unique<mjVFS>();  // ~2 MB: heap only
  mj_defaultVFS(vfs.get());
  const char* vname = "grtc_scene.xml";
  if (mj_makeEmptyFileVFS(vfs.get(), vname, static_cast<int>(xml.size())) != 0)
    throw InputError(fmt::format("scene {}: cannot stage file for the MJCF parser", label));
  const int idx = mj_findFileVFS(vfs.get(), vname);
  std::memcpy(vfs->filedata[idx], xml.data(), xml.size());
  char err[1000] = "";
  mjModel* m = mj_loadXML(vname, vfs.get(), err, sizeof(err));
  mj_deleteVFS(vfs.get());
  if (!m) throw InputError(fmt::format("scene {}: invalid MJCF: {}", label, oneLine(err)));
  return m;
}

std::string name(const mjModel* m, int type, int id) {
  const char* n = mj_id2name(m, type, id);
  return n ? n : fmt::format("#{}", id);
}

int requireId(const mjModel* m, int type, const char* nm, const std::string& label,
              const char* what) {
  const int id = mj_name2id(m, type, nm);
  if (id < 0) throw InputError(fmt::format("scene {}: missing {} '{}' (docs/scenes.md)", label, what, nm));
  return id;
}

const char* customText(const mjModel* m, const char* nm) {
  const int id = mj_name2id(m, mjOBJ_TEXT, nm);
  return id < 0 ? nullptr : m->text_data + m->text_adr[id];
}

}  // namespace

Scene::~Scene() {
  if (model_) mj_deleteModel(model_);
}

std::shared_ptr<const Scene> Scene::loadFile(const std::string& path, const PhysicsConfig& physics) {
  checkReadable(path);  // a clearer message than the parser's
  installMujocoHandlers();
  installPlaneCylinderContacts();  // yaw-invariant resting contacts (plane_cylinder.h)
  std::shared_ptr<Scene> scene(new Scene());
  scene->label_ = path;
  scene->physics_ = physics;
  // From the path itself, so <include> and assets resolve next to the scene.
  char err[1000] = "";
  scene->model_ = mj_loadXML(path.c_str(), nullptr, err, sizeof(err));
  if (!scene->model_) throw InputError(fmt::format("scene {}: invalid MJCF: {}", path, oneLine(err)));
  scene->index(path);
  return scene;
}

std::shared_ptr<const Scene> Scene::loadString(const std::string& xml, const std::string& label,
                                               const PhysicsConfig& physics, const ModelEdit& edit) {
  installMujocoHandlers();
  installPlaneCylinderContacts();  // yaw-invariant resting contacts (plane_cylinder.h)
  std::shared_ptr<Scene> scene(new Scene());
  scene->label_ = label;
  scene->physics_ = physics;
  scene->model_ = compileXml(xml, label);
  if (edit) edit(scene->model_);  // before index(), so the checks see the edited model
  scene->index(label);
  return scene;
}

int Scene::objectIndex(const std::string& nm) const {
  for (size_t i = 0; i < objects_.size(); ++i)
    if (objects_[i].name == nm) return static_cast<int>(i);
  return -1;
}

int Scene::snapshotSize() const {
  const mjModel* m = model_;
  return 1 + m->nq + m->nv + m->na + m->nv + m->nu;
}

void Scene::index(const std::string& label) {
  mjModel* m = model_;

  // Physics settings: ours, not the file's, so every scene simulates alike.
  m->opt.timestep = physics_.timestep_s;
  m->opt.integrator =
      physics_.integrator == PhysicsConfig::Integrator::kImplicit ? mjINT_IMPLICIT : mjINT_EULER;
  if (physics_.cone != PhysicsConfig::Cone::kAsScene)
    m->opt.cone = physics_.cone == PhysicsConfig::Cone::kElliptic ? mjCONE_ELLIPTIC : mjCONE_PYRAMIDAL;
  m->opt.iterations = physics_.solver_iterations;
  m->opt.tolerance = physics_.solver_tolerance;
  if (physics_.override_contacts) {
    for (int g = 0; g < m->ngeom; ++g) {
      for (int k = 0; k < 2; ++k) m->geom_solref[2 * g + k] = physics_.solref[k];
      for (int k = 0; k < 5; ++k) m->geom_solimp[5 * g + k] = physics_.solimp[k];
    }
  }

  // Robot.
  robot_body_ = requireId(m, mjOBJ_BODY, "robot", label, "body");
  const int jx = requireId(m, mjOBJ_JOINT, "robot_x", label, "joint");
  const int jy = requireId(m, mjOBJ_JOINT, "robot_y", label, "joint");
  const int jyaw = requireId(m, mjOBJ_JOINT, "robot_yaw", label, "joint");
  if (m->jnt_type[jx] != mjJNT_SLIDE || m->jnt_type[jy] != mjJNT_SLIDE ||
      m->jnt_type[jyaw] != mjJNT_HINGE)
    throw InputError(fmt::format(
        "scene {}: joints robot_x, robot_y must be slide and robot_yaw hinge", label));
  if (m->jnt_qposadr[jy] != m->jnt_qposadr[jx] + 1 || m->jnt_qposadr[jyaw] != m->jnt_qposadr[jx] + 2)
    throw InputError(fmt::format(
        "scene {}: body 'robot' must declare joints robot_x, robot_y, robot_yaw in that order", label));
  for (int j : {jx, jy, jyaw})
    if (m->jnt_bodyid[j] != robot_body_)
      throw InputError(fmt::format("scene {}: joint '{}' must belong to body 'robot'", label,
                                   name(m, mjOBJ_JOINT, j)));
  robot_qpos_adr_ = m->jnt_qposadr[jx];
  robot_qvel_adr_ = m->jnt_dofadr[jx];
  const int ax = requireId(m, mjOBJ_ACTUATOR, "robot_vx", label, "actuator");
  const int ay = requireId(m, mjOBJ_ACTUATOR, "robot_vy", label, "actuator");
  const int awz = requireId(m, mjOBJ_ACTUATOR, "robot_wz", label, "actuator");
  if (ay != ax + 1 || awz != ax + 2)
    throw InputError(fmt::format(
        "scene {}: actuators robot_vx, robot_vy, robot_wz must be declared in that order", label));
  robot_act_adr_ = ax;
  if (m->body_parentid[robot_body_] != 0)
    throw InputError(fmt::format("scene {}: body 'robot' must be a child of the worldbody", label));
  const mjtNum* bq = m->body_quat + 4 * robot_body_;
  if (std::abs(bq[0] - 1.0) > 1e-9)
    throw InputError(fmt::format(
        "scene {}: body 'robot' must not be rotated (start yaw comes from joint robot_yaw)", label));
  robot_body_x_ = m->body_pos[3 * robot_body_];
  robot_body_y_ = m->body_pos[3 * robot_body_ + 1];
  gripper_site_ = requireId(m, mjOBJ_SITE, "gripper", label, "site");
  if (m->site_bodyid[gripper_site_] != robot_body_)
    throw InputError(fmt::format("scene {}: site 'gripper' must belong to body 'robot'", label));

  // Geom roles; movable objects are bodies with a free joint (one geom each).
  geom_roles_.assign(m->ngeom, GeomRole::kIgnored);
  for (int g = 0; g < m->ngeom; ++g) {
    const int b = m->geom_bodyid[g];
    const bool collides = m->geom_contype[g] != 0 || m->geom_conaffinity[g] != 0;
    if (!collides) continue;
    if (b == 0) {
      geom_roles_[g] = GeomRole::kStatic;
    } else if (b == robot_body_ || m->body_rootid[b] == robot_body_) {
      geom_roles_[g] = GeomRole::kRobot;
    }
  }
  for (int b = 1; b < m->nbody; ++b) {
    if (m->body_jntnum[b] == 0) continue;
    const int j = m->body_jntadr[b];
    if (m->jnt_type[j] != mjJNT_FREE) continue;
    const std::string bname = name(m, mjOBJ_BODY, b);
    if (m->body_parentid[b] != 0)
      throw InputError(fmt::format("scene {}: object body '{}' must be a child of the worldbody", label, bname));
    if (m->body_geomnum[b] != 1)
      throw InputError(fmt::format("scene {}: object body '{}' must have exactly one geom (has {})",
                                   label, bname, m->body_geomnum[b]));
    MovableObject o;
    o.name = bname;
    o.body_id = b;
    o.geom_id = m->body_geomadr[b];
    o.qpos_adr = m->jnt_qposadr[j];
    o.qvel_adr = m->jnt_dofadr[j];
    const mjtNum* sz = m->geom_size + 3 * o.geom_id;
    switch (m->geom_type[o.geom_id]) {
      case mjGEOM_CYLINDER:
        o.shape = ObjectShape::kCylinder;
        o.footprint_radius_m = sz[0];
        o.half_height_m = sz[1];
        break;
      case mjGEOM_BOX:
        o.shape = ObjectShape::kBox;
        o.footprint_radius_m = std::hypot(sz[0], sz[1]);
        o.half_height_m = sz[2];
        break;
      default:
        throw InputError(fmt::format("scene {}: object '{}': geom must be a cylinder or a box", label, bname));
    }
    geom_roles_[o.geom_id] = GeomRole::kObject;
    objects_.push_back(o);
  }
  if (objects_.empty())
    throw InputError(fmt::format("scene {}: no movable objects (bodies with a free joint)", label));

  // Goal marker.
  const char* goal = customText(m, "grtc_goal");
  if (!goal)
    throw InputError(fmt::format("scene {}: no goal marker (<custom><text name=\"grtc_goal\" data=\"BODY\"/>)", label));
  goal_index_ = objectIndex(goal);
  if (goal_index_ < 0)
    throw InputError(fmt::format("scene {}: goal marker names '{}', which is not a movable object", label, goal));
  objects_[goal_index_].is_goal = true;

  // Shelf interior.
  const int sid = mj_name2id(m, mjOBJ_NUMERIC, "grtc_shelf_interior");
  if (sid < 0)
    throw InputError(fmt::format("scene {}: missing <numeric name=\"grtc_shelf_interior\" data=\"xmin xmax ymin ymax\"/>", label));
  if (m->numeric_size[sid] != 4)
    throw InputError(fmt::format("scene {}: grtc_shelf_interior must have 4 numbers, has {}", label, m->numeric_size[sid]));
  const mjtNum* sd = m->numeric_data + m->numeric_adr[sid];
  shelf_ = {sd[0], sd[1], sd[2], sd[3]};
  if (!(shelf_.x_min < shelf_.x_max && shelf_.y_min < shelf_.y_max))
    throw InputError(fmt::format("scene {}: grtc_shelf_interior is empty ({} {} {} {})", label, sd[0], sd[1], sd[2], sd[3]));

  // Gripper geometry, measured in the gripper frame from the finger boxes.
  std::unique_ptr<mjData, void (*)(mjData*)> d(mj_makeData(m), mj_deleteData);
  mj_forward(m, d.get());
  const mjtNum* sp = d->site_xpos + 3 * gripper_site_;
  const mjtNum* sm = d->site_xmat + 9 * gripper_site_;  // row-major, columns are site axes
  auto toGripper = [&](const mjtNum* p, mjtNum out[3]) {
    mjtNum rel[3] = {p[0] - sp[0], p[1] - sp[1], p[2] - sp[2]};
    mju_mulMatTVec(out, sm, rel, 3, 3);
  };
  const int fl = requireId(m, mjOBJ_GEOM, "finger_left", label, "geom");
  const int fr = requireId(m, mjOBJ_GEOM, "finger_right", label, "geom");
  double half_gap = 1e9, tip = -1e9, root = 1e9;
  for (int f : {fl, fr}) {
    if (m->geom_type[f] != mjGEOM_BOX)
      throw InputError(fmt::format("scene {}: geom '{}' must be a box", label, name(m, mjOBJ_GEOM, f)));
    mjtNum c[3];
    toGripper(d->geom_xpos + 3 * f, c);
    // Axis-aligned in the gripper frame (facts.md): box extents map directly.
    mjtNum rot[9];
    mju_mulMatTMat(rot, sm, d->geom_xmat + 9 * f, 3, 3, 3);
    const mjtNum* s = m->geom_size + 3 * f;
    double ext[3];
    for (int r = 0; r < 3; ++r)
      ext[r] = std::abs(rot[3 * r]) * s[0] + std::abs(rot[3 * r + 1]) * s[1] + std::abs(rot[3 * r + 2]) * s[2];
    half_gap = std::min(half_gap, std::abs(c[1]) - ext[1]);
    tip = std::max(tip, c[0] + ext[0]);
    root = std::min(root, c[0] - ext[0]);
    gripper_.finger_half_height_m = ext[2];
  }
  if (half_gap <= 0)
    throw InputError(fmt::format("scene {}: fingers overlap the gripper site (no gap)", label));
  gripper_.inner_half_gap_m = half_gap;
  gripper_.tip_x_m = tip;
  gripper_.palm_x_m = root;
  // Gripper site in the robot base frame (robot joints at zero at load time
  // only if qpos0 is zero for them; use the body frame directly instead).
  const mjtNum* spos = m->site_pos + 3 * gripper_site_;
  const mjtNum* squat = m->site_quat + 4 * gripper_site_;
  gripper_in_base_ = {spos[0], spos[1], 2.0 * std::atan2(squat[3], squat[0])};

  // Start state checks: objects inside the shelf, none overlapping, robot clear of the shelf.
  for (const auto& o : objects_) {
    const mjtNum* q = d->qpos + o.qpos_adr;
    if (!std::isfinite(q[0]) || !std::isfinite(q[1]) || !shelf_.containsDisc(q[0], q[1], o.footprint_radius_m, 1e-3))
      throw InputError(fmt::format("scene {}: object '{}' at ({:.3f}, {:.3f}) is outside the shelf interior", label, o.name, q[0], q[1]));
  }
  for (int c = 0; c < d->ncon; ++c) {
    const mjContact& con = d->contact[c];
    const GeomRole r1 = geom_roles_[con.geom1], r2 = geom_roles_[con.geom2];
    const std::string n1 = name(m, mjOBJ_GEOM, con.geom1), n2 = name(m, mjOBJ_GEOM, con.geom2);
    if (r1 == GeomRole::kObject && r2 == GeomRole::kObject && con.dist < -1e-3)
      throw InputError(fmt::format("scene {}: objects overlap at start: geoms '{}' and '{}' ({:.1f} mm)", label, n1, n2, -1e3 * con.dist));
    const bool robot_static = (r1 == GeomRole::kRobot && r2 == GeomRole::kStatic) ||
                              (r2 == GeomRole::kRobot && r1 == GeomRole::kStatic);
    if (robot_static && con.dist < 0)  // the same rule as World's validity check
      throw InputError(fmt::format("scene {}: robot touches the shelf at start: geoms '{}' and '{}'", label, n1, n2));
  }
}

}  // namespace grtc::sim
