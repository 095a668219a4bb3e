#include "grtc/render3d/view3d.h"

#include <cairo.h>
#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "grtc/render3d/headless_gl.h"
#include "grtc/sim/mujoco_guard.h"

namespace grtc::render3d {
namespace {

// The top-down pictures' colours (scene_render.cc), so both views read alike.
constexpr float kGoalRgba[4] = {0.25f, 0.70f, 0.32f, 1.0f};
constexpr float kOtherRgba[4] = {0.95f, 0.62f, 0.25f, 1.0f};
constexpr int kMaxGeoms = 2000;

void recolour(mjModel* m, const sim::Scene& scene) {
  for (const sim::MovableObject& o : scene.objects()) {
    const float* c = o.is_goal ? kGoalRgba : kOtherRgba;
    for (int g = 0; g < m->ngeom; ++g) {
      if (m->geom_bodyid[g] != o.body_id) continue;
      m->geom_matid[g] = -1;  // a material's colour would win over the geom's
      std::copy(c, c + 4, m->geom_rgba + 4 * g);
    }
  }
}

}  // namespace

Camera3d Camera3d::shelfFromRobot(const sim::Scene& scene) {
  const sim::ShelfInterior& s = scene.shelf();
  const sim::MovableObject& goal = scene.goal();
  // The shelf floor: the goal's start height less its half height.
  const double floor_z = scene.model()->qpos0[goal.qpos_adr + 2] - goal.half_height_m;
  Camera3d c;
  c.lookat = {0.5 * (s.x_min + s.x_max) - 0.02, 0.5 * (s.y_min + s.y_max), floor_z + 0.04};
  c.distance_m = 0.85 + 1.1 * std::max(s.x_max - s.x_min, s.y_max - s.y_min);
  c.azimuth_deg = 0.0;      // looking along +x, into the shelf's open side
  c.elevation_deg = -38.0;  // high enough to see past the arm into the shelf
  return c;
}

void Camera3d::applyTo(mjvCamera& cam) const {
  cam.type = mjCAMERA_FREE;
  std::copy(lookat.begin(), lookat.end(), cam.lookat);
  cam.distance = distance_m;
  cam.azimuth = azimuth_deg;
  cam.elevation = elevation_deg;
}

SceneRenderer3d::SceneRenderer3d(const sim::Scene& scene, View3dOptions options, Target target)
    : scene_(scene), options_(std::move(options)), target_(target) {
  if (options_.width < 16 || options_.width > 8192 || options_.height < 16 || options_.height > 8192)
    throw InputError(fmt::format("3d view: size {}x{} outside 16..8192 pixels", options_.width, options_.height));
  sim::installMujocoHandlers();
  model_ = mj_copyModel(nullptr, scene.model());
  if (!model_) throw std::runtime_error("mj_copyModel failed");
  model_->vis.global.offwidth = options_.width;
  model_->vis.global.offheight = options_.height;
  model_->vis.quality.offsamples = std::max(0, options_.samples);
  recolour(model_, scene);
  mjv_defaultOption(&opt_);
  mjv_defaultScene(&scn_);
  mjr_defaultContext(&con_);
  mjv_makeScene(model_, &scn_, kMaxGeoms);
  scn_.flags[mjRND_SHADOW] = options_.shadows ? 1 : 0;
  scn_.flags[mjRND_REFLECTION] = 0;
  try {
    mjr_makeContext(model_, &con_, mjFONTSCALE_100);
  } catch (const std::runtime_error& e) {  // our MuJoCo error handler's
    mjv_freeScene(&scn_);
    mj_deleteModel(model_);
    throw GlUnavailable(fmt::format("MuJoCo's renderer cannot use the GL context: {}", e.what()));
  }
  mjr_setBuffer(target_ == Target::kOffscreen ? mjFB_OFFSCREEN : mjFB_WINDOW, &con_);
  if (target_ == Target::kOffscreen && con_.currentBuffer != mjFB_OFFSCREEN) {
    mjr_freeContext(&con_);
    mjv_freeScene(&scn_);
    mj_deleteModel(model_);
    throw GlUnavailable("the GL context has no framebuffer objects for offscreen rendering");
  }
}

SceneRenderer3d::~SceneRenderer3d() {
  mjr_freeContext(&con_);
  mjv_freeScene(&scn_);
  mj_deleteModel(model_);
}

void SceneRenderer3d::draw(const mjData* data, const mjvCamera& camera, int width, int height) {
  mjvCamera cam = camera;
  // mjv_updateScene only reads the data; the copy of the model matches its layout.
  mjv_updateScene(model_, const_cast<mjData*>(data), &opt_, nullptr, &cam, mjCAT_ALL, &scn_);
  if (target_ == Target::kOffscreen) {
    width = std::min(width, con_.offWidth);
    height = std::min(height, con_.offHeight);
  }
  viewport_ = {0, 0, width, height};
  mjr_render(viewport_, &scn_, &con_);
  if (!options_.caption.empty())
    mjr_overlay(mjFONT_NORMAL, mjGRID_TOPLEFT, viewport_, options_.caption.c_str(), nullptr, &con_);
}

Image SceneRenderer3d::read() const {
  Image img;
  img.width = viewport_.width;
  img.height = viewport_.height;
  std::vector<uint8_t> flipped(3 * static_cast<size_t>(img.width) * img.height);
  mjr_readPixels(flipped.data(), nullptr, viewport_, &con_);
  img.rgb.resize(flipped.size());
  const size_t row = 3 * static_cast<size_t>(img.width);
  for (int y = 0; y < img.height; ++y)  // GL's rows start at the bottom
    std::copy_n(flipped.begin() + (img.height - 1 - y) * row, row, img.rgb.begin() + y * row);
  return img;
}

Image SceneRenderer3d::render(const mjData* data, const Camera3d& camera) {
  mjvCamera cam;
  mjv_defaultCamera(&cam);
  camera.applyTo(cam);
  draw(data, cam, options_.width, options_.height);
  return read();
}

std::array<double, 2> SceneRenderer3d::project(const std::array<double, 3>& p) const {
  // mjr_render draws a mono view from the average of the two eye cameras.
  const mjvGLCamera c = mjv_averageCamera(&scn_.camera[0], &scn_.camera[1]);
  const double f[3] = {c.forward[0], c.forward[1], c.forward[2]};
  const double u[3] = {c.up[0], c.up[1], c.up[2]};
  const double r[3] = {f[1] * u[2] - f[2] * u[1], f[2] * u[0] - f[0] * u[2], f[0] * u[1] - f[1] * u[0]};
  const double d[3] = {p[0] - c.pos[0], p[1] - c.pos[1], p[2] - c.pos[2]};
  const double x = d[0] * r[0] + d[1] * r[1] + d[2] * r[2];
  const double y = d[0] * u[0] + d[1] * u[1] + d[2] * u[2];
  const double z = d[0] * f[0] + d[1] * f[1] + d[2] * f[2];
  if (z <= 0) return {-1, -1};
  // mjr_render's frustum: its width follows the viewport's aspect ratio.
  const double half_h = 0.5 * (c.frustum_top - c.frustum_bottom);
  const double half_w = half_h * viewport_.width / viewport_.height;
  const double xn = (c.frustum_near * x / z - c.frustum_center) / half_w;
  const double yn = (c.frustum_near * y / z - 0.5 * (c.frustum_top + c.frustum_bottom)) / half_h;
  return {0.5 * (xn + 1.0) * viewport_.width, 0.5 * (1.0 - yn) * viewport_.height};
}

void writePng(const Image& image, const std::string& path) {
  cairo_surface_t* s = cairo_image_surface_create(CAIRO_FORMAT_RGB24, image.width, image.height);
  cairo_surface_flush(s);
  unsigned char* px = cairo_image_surface_get_data(s);
  const int stride = cairo_image_surface_get_stride(s);
  for (int y = 0; y < image.height; ++y) {
    auto* out = reinterpret_cast<uint32_t*>(px + static_cast<size_t>(y) * stride);
    for (int x = 0; x < image.width; ++x) {
      const auto c = image.at(x, y);
      out[x] = (uint32_t{c[0]} << 16) | (uint32_t{c[1]} << 8) | c[2];
    }
  }
  cairo_surface_mark_dirty(s);
  const cairo_status_t st = cairo_surface_write_to_png(s, path.c_str());
  cairo_surface_destroy(s);
  if (st != CAIRO_STATUS_SUCCESS)
    throw InputError(fmt::format("{}: cannot write the picture ({})", path, cairo_status_to_string(st)));
}

void renderScene3d(const sim::World& world, const std::string& path, const View3dOptions& options) {
  if (path.size() < 4 || path.compare(path.size() - 4, 4, ".png") != 0)
    throw InputError(fmt::format("{}: a 3d picture is a .png", path));
  const auto gl = HeadlessGl::create();
  SceneRenderer3d renderer(world.scene(), options);
  writePng(renderer.render(world.data(), Camera3d::shelfFromRobot(world.scene())), path);
}

}  // namespace grtc::render3d
