#include "grtc/viewer/glfw_view.h"

#include <GLFW/glfw3.h>
#include <fmt/format.h>
#include <spdlog/spdlog.h>

#include <cstdlib>

#include "grtc/render3d/headless_gl.h"

namespace grtc::viewer {
namespace {

std::string glfwLastError() {
  const char* what = nullptr;
  glfwGetError(&what);
  return what ? what : "no reason given";
}

GlfwView* viewOf(GLFWwindow* w) { return static_cast<GlfwView*>(glfwGetWindowUserPointer(w)); }

}  // namespace

GlfwView::GlfwView(GlfwViewOptions options) : options_(std::move(options)) {
  if (!glfwInit()) {
    const char* display = std::getenv("DISPLAY");
    throw render3d::GlUnavailable(fmt::format("no display for the viewer window ({}; DISPLAY={}): use a desktop "
                                              "session, xvfb-run (Debian package xvfb), or grtc-scene render --view 3d",
                                              glfwLastError(), display ? display : "unset"));
  }
  glfwWindowHint(GLFW_SAMPLES, 4);
  window_ = glfwCreateWindow(options_.width, options_.height, "grtc-viewer: waiting for GRTC_SCENE", nullptr, nullptr);
  if (!window_) {
    const std::string why = glfwLastError();
    glfwTerminate();
    throw render3d::GlUnavailable(fmt::format("no GL window: {}", why));
  }
  glfwMakeContextCurrent(window_);
  glfwSwapInterval(1);
  glfwSetWindowUserPointer(window_, this);
  glfwSetCursorPosCallback(window_, [](GLFWwindow* w, double x, double y) { viewOf(w)->onMouse(x, y); });
  glfwSetScrollCallback(window_, [](GLFWwindow* w, double, double dy) {
    GlfwView* v = viewOf(w);
    if (!v->renderer_) return;
    mjv_moveCamera(v->renderer_->model(), mjMOUSE_ZOOM, 0, -0.05 * dy, v->renderer_->scene(), &v->camera_);
    v->dirty_ = true;
  });
  glfwSetKeyCallback(window_, [](GLFWwindow* w, int key, int, int action, int) {
    if (action != GLFW_PRESS) return;
    GlfwView* v = viewOf(w);
    if (key == GLFW_KEY_ESCAPE) v->done_ = true;
    if (key == GLFW_KEY_BACKSPACE && v->scene_) {
      render3d::Camera3d::shelfFromRobot(*v->scene_).applyTo(v->camera_);
      v->dirty_ = true;
    }
  });
  using GetString = const unsigned char* (*)(unsigned int);
  auto get_string = reinterpret_cast<GetString>(glfwGetProcAddress("glGetString"));
  const unsigned char* renderer = get_string ? get_string(0x1F01 /* GL_RENDERER */) : nullptr;
  description_ = fmt::format("GLFW {} on {}", glfwGetVersionString(),
                             renderer ? reinterpret_cast<const char*>(renderer) : "an unknown renderer");
}

GlfwView::~GlfwView() {
  renderer_.reset();  // its GL objects belong to the window's context
  glfwDestroyWindow(window_);
  glfwTerminate();
}

void GlfwView::setScene(std::shared_ptr<const sim::Scene> scene) {
  glfwMakeContextCurrent(window_);
  renderer_.reset();
  scene_ = std::move(scene);
  world_ = nullptr;
  render3d::View3dOptions o;
  o.shadows = options_.shadows;
  try {
    renderer_ = std::make_unique<render3d::SceneRenderer3d>(*scene_, o, render3d::SceneRenderer3d::Target::kWindow);
  } catch (const render3d::GlUnavailable& e) {  // the window's context cannot run MuJoCo's renderer
    failure_ = e.what();
    done_ = true;
    return;
  }
  mjv_defaultCamera(&camera_);
  render3d::Camera3d::shelfFromRobot(*scene_).applyTo(camera_);
  glfwSetWindowTitle(window_, fmt::format("grtc-viewer: {} (waiting for GRTC_WORLD_STATE)", scene_->label()).c_str());
}

void GlfwView::show(const sim::World& world, int64_t state_id, const std::string& caption) {
  if (!renderer_) return;
  world_ = &world;
  state_id_ = state_id;
  frames_of_state_ = 0;
  renderer_->setCaption(caption);
  glfwSetWindowTitle(window_, ("grtc-viewer: " + caption).c_str());
  dirty_ = true;
}

void GlfwView::onMouse(double x, double y) {
  const double dx = x - last_x_, dy = y - last_y_;
  last_x_ = x;
  last_y_ = y;
  if (!renderer_) return;
  const bool left = glfwGetMouseButton(window_, GLFW_MOUSE_BUTTON_LEFT) == GLFW_PRESS;
  const bool right = glfwGetMouseButton(window_, GLFW_MOUSE_BUTTON_RIGHT) == GLFW_PRESS;
  if (!left && !right) return;
  int w = 0, h = 0;
  glfwGetWindowSize(window_, &w, &h);
  if (h <= 0) return;
  mjv_moveCamera(renderer_->model(), left ? mjMOUSE_ROTATE_V : mjMOUSE_MOVE_V, dx / h, dy / h, renderer_->scene(),
                 &camera_);
  dirty_ = true;
}

void GlfwView::refresh() {
  glfwPollEvents();
  if (glfwWindowShouldClose(window_)) done_ = true;
  // Software GL draws a frame in tens of milliseconds: only when something
  // changed, and on every step while a screenshot waits for its frames.
  const bool shot_pending = !options_.screenshot.empty() && world_;
  if (renderer_ && world_ && (dirty_ || shot_pending)) draw();
}

void GlfwView::draw() {
  glfwMakeContextCurrent(window_);
  int w = 0, h = 0;
  glfwGetFramebufferSize(window_, &w, &h);
  if (w <= 0 || h <= 0) return;  // minimised
  renderer_->draw(world_->data(), camera_, w, h);
  ++frames_of_state_;
  dirty_ = false;
  if (!options_.screenshot_dir.empty() && shot_state_id_ != state_id_) {
    shot_state_id_ = state_id_;
    const std::string path = fmt::format("{}/state_{}.png", options_.screenshot_dir, state_id_);
    render3d::writePng(renderer_->read(), path);
    spdlog::info("wrote {}", path);
  }
  if (!options_.screenshot.empty() && frames_of_state_ >= options_.frames) {
    render3d::writePng(renderer_->read(), options_.screenshot);
    spdlog::info("wrote {} (state {})", options_.screenshot, state_id_);
    done_ = true;
  }
  glfwSwapBuffers(window_);
}

}  // namespace grtc::viewer
