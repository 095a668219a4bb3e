// Top-down pictures of a world state, optionally with a plan drawn over it.
//
// The picture shows the table, the shelf walls and interior, every movable
// object labelled with its id (the goal in green), and the robot as the
// top-down outlines of its box geoms (base, forearm, wrist, palm, fingers).
// World x points right and y up. The file type follows the extension:
// .png (cairo image surface) or .svg (cairo SVG surface).
#pragma once

#include <array>
#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "grtc/common/angles.h"
#include "grtc/sim/world.h"

namespace grtc::sim {

/// A region of the world plane to draw, and its resolution.
struct RenderView {
  double x_min = -0.45, x_max = 1.85;  ///< world metres
  double y_min = -0.55, y_max = 0.55;
  double pixels_per_m = 650.0;         ///< PNG pixels (SVG points) per metre

  /// Robot base and shelf together (the default).
  static RenderView full() { return {}; }
  /// The shelf and the gripper in front of it, magnified.
  static RenderView shelf() { return {0.85, 1.85, -0.42, 0.33, 1100.0}; }
};

/// One state of a plan, as far as a picture needs it.
struct PathState {
  Pose2 robot;                ///< robot base pose (world frame)
  std::vector<Pose2> objects;  ///< per Scene::objects() index
};

/// A push action's target region (the paper's disc, radius d / 2 = 0.1 m).
struct TargetDisc {
  double x = 0.0, y = 0.0;
  double radius_m = 0.1;
};

struct RenderOptions {
  std::string title;              ///< empty: the scene label
  RenderView view = RenderView::full();
  /// When not empty: the gripper reference point's path (a dot per state),
  /// the objects' final poses as dashed outlines and the final gripper outline.
  std::vector<PathState> path;
  /// Video frames: when not empty, up to two lines (the first bold) that
  /// replace the title, the summary line and the legend.
  std::vector<std::string> caption;
  /// The gripper reference point's trail so far (x, y; oldest first), a line.
  std::vector<std::array<double, 2>> trail;
  std::optional<TargetDisc> target;  ///< drawn as a dashed disc with its centre
};

/// Draws the world's current geom poses (as of its last mj_forward or
/// mj_step) to `out_path`. Throws InputError for an extension other than
/// .png or .svg, or when the file cannot be written.
void renderScene(const World& world, const std::string& out_path, const RenderOptions& opts = {});

/// Pictures of many states of one scene into one reused image (video
/// frames): the same drawing as renderScene, as packed RGB bytes.
class FrameRenderer {
 public:
  FrameRenderer(std::shared_ptr<const Scene> scene, const RenderView& view);
  ~FrameRenderer();
  FrameRenderer(const FrameRenderer&) = delete;
  FrameRenderer& operator=(const FrameRenderer&) = delete;

  /// Rounded up to even numbers (what video encoders accept).
  int width() const;
  int height() const;
  /// The world region's pixels {x0, y0, x1, y1} (x1, y1 exclusive); outside
  /// it are the caption, the axes and their labels.
  std::array<int, 4> worldBox() const;
  /// Draws `state` (a Snapshot of the scene) with `opts` (its view is
  /// ignored: the renderer's) and returns the pixels: rows top to bottom,
  /// 3 bytes (R, G, B) each, width() * height() * 3 in all.
  const std::vector<uint8_t>& render(const Snapshot& state, const RenderOptions& opts);
  /// The last picture as a PNG file; throws InputError when it cannot be written.
  void writePng(const std::string& path) const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

/// Reads the "states" of a plan file (format "grtc-plan", version 1,
/// docs/scenes.md) for drawing over `scene`. Throws InputError naming the
/// file and the field when the file is missing, malformed or names objects
/// the scene does not have.
std::vector<PathState> readPlanPath(const std::string& plan_path, const Scene& scene);

}  // namespace grtc::sim
