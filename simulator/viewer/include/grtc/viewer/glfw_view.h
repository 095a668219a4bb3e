// grtc-viewer's window: MuJoCo's renderer in a GLFW window, for a lab machine
// with a display (or a virtual X server: xvfb-run). Left drag turns the
// camera, right drag moves it, the wheel zooms, Backspace resets it to the
// shelf from the robot's side, Esc or the window's close button quit.
#pragma once

#include <mujoco/mujoco.h>

#include <memory>
#include <string>

#include "grtc/render3d/view3d.h"
#include "grtc/viewer/viewer_node.h"

struct GLFWwindow;

namespace grtc::viewer {

struct GlfwViewOptions {
  int width = 960, height = 720;
  bool shadows = true;
  /// When set: after `frames` frames of a world state, write the window's
  /// picture here (PNG) and end.
  std::string screenshot;
  int frames = 3;
  /// When set: one PNG per world state shown, DIR/state_<id>.png.
  std::string screenshot_dir;
};

class GlfwView : public Display {
 public:
  /// Opens the window. Throws render3d::GlUnavailable when there is no
  /// display or no GL context for it (the message says which).
  explicit GlfwView(GlfwViewOptions options);
  ~GlfwView() override;
  GlfwView(const GlfwView&) = delete;
  GlfwView& operator=(const GlfwView&) = delete;

  void setScene(std::shared_ptr<const sim::Scene> scene) override;
  void show(const sim::World& world, int64_t state_id, const std::string& caption) override;
  void refresh() override;
  bool done() const override { return done_; }

  /// Why the view ended on its own, when it could not draw ("" otherwise).
  const std::string& failure() const { return failure_; }
  /// "GLFW 3.3.8 ... on llvmpipe ...": what draws the window.
  std::string describe() const { return description_; }

 private:
  void draw();
  void onMouse(double x, double y);

  GlfwViewOptions options_;
  GLFWwindow* window_ = nullptr;
  std::string description_, failure_;
  std::shared_ptr<const sim::Scene> scene_;
  std::unique_ptr<render3d::SceneRenderer3d> renderer_;
  mjvCamera camera_{};
  const sim::World* world_ = nullptr;
  int64_t state_id_ = 0, shot_state_id_ = 0;
  int frames_of_state_ = 0;
  bool dirty_ = false, done_ = false;
  double last_x_ = 0, last_y_ = 0;
};

}  // namespace grtc::viewer
