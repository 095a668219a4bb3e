// Perspective pictures of a world state with MuJoCo's own renderer (mjv/mjr).
//
// The renderer draws a copy of the scene's model, recoloured like the
// top-down pictures (scene_render.h): the goal green, the other objects
// orange. It needs a current GL context: a HeadlessGl (headless_gl.h) for
// pictures, or a window's for grtc-viewer.
#pragma once

#include <mujoco/mujoco.h>

#include <array>
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "grtc/sim/scene.h"
#include "grtc/sim/world.h"

namespace grtc::render3d {

/// A free camera aimed at `lookat` (MuJoCo's mjCAMERA_FREE conventions:
/// azimuth 0 looks along +x, negative elevation looks down).
struct Camera3d {
  std::array<double, 3> lookat{0, 0, 0};
  double distance_m = 2.0;
  double azimuth_deg = 0.0;
  double elevation_deg = -30.0;

  /// The shelf seen from the robot's side (from -x, over the arm), slightly above.
  static Camera3d shelfFromRobot(const sim::Scene& scene);
  void applyTo(mjvCamera& cam) const;
};

/// 8-bit RGB pixels, the top row first.
struct Image {
  int width = 0, height = 0;
  std::vector<uint8_t> rgb;
  std::array<uint8_t, 3> at(int column, int row) const {
    const size_t i = 3 * (static_cast<size_t>(row) * width + column);
    return {rgb[i], rgb[i + 1], rgb[i + 2]};
  }
};

struct View3dOptions {
  int width = 960, height = 720;  ///< offscreen pictures (a window has its own size)
  bool shadows = true;            ///< the costliest part in software GL (BENCHMARKS.md)
  int samples = 4;                ///< multisampling of the offscreen buffer (0: none)
  std::string caption;            ///< drawn at the top left when not empty
};

class SceneRenderer3d {
 public:
  enum class Target { kOffscreen, kWindow };
  /// Uploads the scene to the current GL context. Throws GlUnavailable when
  /// the context cannot run MuJoCo's renderer, InputError for a size outside
  /// 16..8192 pixels.
  SceneRenderer3d(const sim::Scene& scene, View3dOptions options = {}, Target target = Target::kOffscreen);
  ~SceneRenderer3d();
  SceneRenderer3d(const SceneRenderer3d&) = delete;
  SceneRenderer3d& operator=(const SceneRenderer3d&) = delete;

  /// Draws `data` (a state of the scene, after mj_forward) as seen by
  /// `camera` into a viewport of width x height pixels of the target.
  void draw(const mjData* data, const mjvCamera& camera, int width, int height);
  /// The last drawn frame, read back from the target.
  Image read() const;
  /// Offscreen: draw at the options' size, then read.
  Image render(const mjData* data, const Camera3d& camera);
  /// Where a world point appears in the last frame: (column, row from the
  /// top) in pixels; behind the camera gives a negative column and row.
  std::array<double, 2> project(const std::array<double, 3>& world_point) const;

  const mjModel* model() const { return model_; }
  /// The scene of the last draw (mjv_moveCamera reads it).
  const mjvScene* scene() const { return &scn_; }
  const View3dOptions& options() const { return options_; }
  void setCaption(std::string caption) { options_.caption = std::move(caption); }

 private:
  const sim::Scene& scene_;
  View3dOptions options_;
  Target target_;
  mjModel* model_ = nullptr;  ///< our recoloured copy
  mjvScene scn_{};
  mjvOption opt_{};
  mjrContext con_{};
  mjrRect viewport_{0, 0, 0, 0};
};

/// Writes a PNG (cairo). Throws InputError when the file cannot be written.
void writePng(const Image& image, const std::string& path);

/// A picture of the world's current state (as of its last mj_forward or
/// mj_step) from shelfFromRobot(), headless (HeadlessGl). Throws
/// GlUnavailable without a GL context, InputError for a path not ending in
/// .png or one that cannot be written.
void renderScene3d(const sim::World& world, const std::string& path, const View3dOptions& options = {});

}  // namespace grtc::render3d
