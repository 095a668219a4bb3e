// Video frames in MuJoCo's 3D view (grtc-replay --video OUT --view 3d): the
// state drawn by SceneRenderer3d from Camera3d::shelfFromRobot on a headless
// GL context, under a caption band drawn with cairo like the top-down
// frames' caption, and the target disc and the gripper's trail projected
// into the picture. A sim::VideoFrameSource, so that sim::writeVideo (in
// grtc_sim, which links no GL) encodes it like any other video.
#pragma once

#include <memory>
#include <string>
#include <vector>

#include "grtc/render3d/headless_gl.h"
#include "grtc/render3d/view3d.h"
#include "grtc/sim/video.h"
#include "grtc/sim/world.h"

namespace grtc::render3d {

class VideoFrames3d : public sim::VideoFrameSource {
 public:
  /// Height of the caption band above the picture, pixels.
  static constexpr int kCaptionBandPx = 52;

  /// Frames `width_px` wide (even; the 3D picture 3:4 below the band).
  /// `gl`: a context already made current on this thread, else one is made
  /// here (HeadlessGl::create: GlUnavailable when none can be). Throws
  /// InputError for a width outside 64..3840.
  VideoFrames3d(std::shared_ptr<const sim::Scene> scene, int width_px, std::unique_ptr<HeadlessGl> gl = nullptr,
                bool shadows = true);
  ~VideoFrames3d() override;

  int width() const override { return width_; }
  int height() const override { return height_; }
  const std::vector<uint8_t>& render(const sim::Snapshot& state, const sim::RenderOptions& opts) override;
  void writePng(const std::string& path) const override;
  /// "EGL surfaceless (...)" or "OSMesa (...)".
  std::string glDescription() const { return gl_->describe(); }

 private:
  std::shared_ptr<const sim::Scene> scene_;
  std::unique_ptr<HeadlessGl> gl_;  ///< before the renderer: its context must outlive it
  int width_ = 0, height_ = 0;
  std::unique_ptr<SceneRenderer3d> renderer_;
  sim::World world_;
  Camera3d camera_;
  double floor_z_ = 0.0, trail_z_ = 0.0;
  std::vector<uint8_t> rgb_;
};

}  // namespace grtc::render3d
