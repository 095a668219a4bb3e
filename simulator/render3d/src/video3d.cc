#include "grtc/render3d/video3d.h"

#include <cairo.h>
#include <fmt/format.h>
#include <mujoco/mujoco.h>

#include <algorithm>
#include <cmath>
#include <numbers>

#include "grtc/common/errors.h"

namespace grtc::render3d {
namespace {

// The top-down frames' colours for the same things (scene_render.cc).
constexpr double kTarget[3] = {0.55, 0.20, 0.70};
constexpr double kTrail[3] = {0.10, 0.30, 0.85};
constexpr double kInk[3] = {0.15, 0.15, 0.15};
constexpr double kBand[3] = {0.97, 0.95, 0.90};
constexpr double kMarginPx = 12;

int even(int v) { return v + (v & 1); }

// A caption line shrinks to fit the frame's width rather than run off it.
void captionLine(cairo_t* cr, double y, const std::string& s, double size_px, bool bold, int width) {
  cairo_select_font_face(cr, "DejaVu Sans", CAIRO_FONT_SLANT_NORMAL,
                         bold ? CAIRO_FONT_WEIGHT_BOLD : CAIRO_FONT_WEIGHT_NORMAL);
  cairo_set_font_size(cr, size_px);
  cairo_text_extents_t e;
  cairo_text_extents(cr, s.c_str(), &e);
  const double room = width - 2 * kMarginPx;
  if (e.x_advance > room) cairo_set_font_size(cr, size_px * room / e.x_advance);
  cairo_set_source_rgb(cr, kInk[0], kInk[1], kInk[2]);
  cairo_move_to(cr, kMarginPx, y);
  cairo_show_text(cr, s.c_str());
}

}  // namespace

VideoFrames3d::VideoFrames3d(std::shared_ptr<const sim::Scene> scene, int width_px, std::unique_ptr<HeadlessGl> gl,
                             bool shadows)
    : scene_(std::move(scene)), gl_(std::move(gl)), world_(scene_), camera_(Camera3d::shelfFromRobot(*scene_)) {
  if (width_px < 64 || width_px > 3840)
    throw InputError(fmt::format("3d video: width {} outside 64..3840 pixels", width_px));
  if (!gl_) gl_ = HeadlessGl::create();
  width_ = even(width_px);
  const int picture_h = even(width_ * 3 / 4);
  height_ = kCaptionBandPx + picture_h;
  View3dOptions o;
  o.width = width_;
  o.height = picture_h;
  o.shadows = shadows;
  renderer_ = std::make_unique<SceneRenderer3d>(*scene_, o);
  const sim::MovableObject& goal = scene_->goal();
  floor_z_ = scene_->model()->qpos0[goal.qpos_adr + 2] - goal.half_height_m;
  trail_z_ = floor_z_ + goal.half_height_m;  // about the gripper's height over the shelf floor
  rgb_.assign(3 * static_cast<size_t>(width_) * height_, 0);
}

VideoFrames3d::~VideoFrames3d() = default;

const std::vector<uint8_t>& VideoFrames3d::render(const sim::Snapshot& state, const sim::RenderOptions& opts) {
  world_.restore(state);
  mj_forward(world_.model(), world_.data());
  const Image img = renderer_->render(world_.data(), camera_);

  // The picture into a cairo surface below the band, then the overlays.
  cairo_surface_t* s = cairo_image_surface_create(CAIRO_FORMAT_RGB24, width_, height_);
  cairo_surface_flush(s);
  unsigned char* px = cairo_image_surface_get_data(s);
  const int stride = cairo_image_surface_get_stride(s);
  for (int y = 0; y < img.height; ++y) {
    auto* out = reinterpret_cast<uint32_t*>(px + static_cast<size_t>(y + kCaptionBandPx) * stride);
    const uint8_t* in = img.rgb.data() + 3 * static_cast<size_t>(y) * img.width;
    for (int x = 0; x < img.width; ++x) out[x] = (uint32_t{in[3 * x]} << 16) | (uint32_t{in[3 * x + 1]} << 8) | in[3 * x + 2];
  }
  cairo_surface_mark_dirty(s);
  cairo_t* cr = cairo_create(s);
  cairo_rectangle(cr, 0, 0, width_, kCaptionBandPx);
  cairo_set_source_rgb(cr, kBand[0], kBand[1], kBand[2]);
  cairo_fill(cr);

  // World points into the frame: the projection is the last draw's.
  auto toFrame = [&](double x, double y, double z, double& u, double& v) {
    const auto p = renderer_->project({x, y, z});
    u = p[0], v = p[1] + kCaptionBandPx;
    return p[0] >= 0;
  };
  cairo_rectangle(cr, 0, kCaptionBandPx, width_, height_ - kCaptionBandPx);
  cairo_clip(cr);
  if (opts.target) {
    const sim::TargetDisc& t = *opts.target;
    constexpr int kSides = 72;
    bool drawn = true;
    cairo_new_path(cr);
    for (int k = 0; k <= kSides && drawn; ++k) {
      const double a = 2 * std::numbers::pi * k / kSides;
      double u, v;
      drawn = toFrame(t.x + t.radius_m * std::cos(a), t.y + t.radius_m * std::sin(a), floor_z_ + 0.001, u, v);
      cairo_line_to(cr, u, v);
    }
    if (drawn) {
      cairo_set_source_rgba(cr, kTarget[0], kTarget[1], kTarget[2], 0.15);
      cairo_fill_preserve(cr);
      const double dash[2] = {6.0, 4.0};
      cairo_set_dash(cr, dash, 2, 0);
      cairo_set_line_width(cr, 2.0);
      cairo_set_source_rgb(cr, kTarget[0], kTarget[1], kTarget[2]);
      cairo_stroke(cr);
      cairo_set_dash(cr, nullptr, 0, 0);
    }
    cairo_new_path(cr);
  }
  if (opts.trail.size() >= 2) {
    cairo_new_path(cr);
    for (const auto& q : opts.trail) {
      double u, v;
      if (toFrame(q[0], q[1], trail_z_, u, v)) cairo_line_to(cr, u, v);
    }
    cairo_set_line_join(cr, CAIRO_LINE_JOIN_ROUND);
    cairo_set_line_width(cr, 2.0);
    cairo_set_source_rgba(cr, kTrail[0], kTrail[1], kTrail[2], 0.75);
    cairo_stroke(cr);
  }
  cairo_reset_clip(cr);
  if (!opts.caption.empty()) captionLine(cr, 20, opts.caption[0], 15, true, width_);
  if (opts.caption.size() > 1) captionLine(cr, 42, opts.caption[1], 12, false, width_);
  cairo_destroy(cr);
  cairo_surface_flush(s);

  for (int y = 0; y < height_; ++y) {
    const auto* in = reinterpret_cast<const uint32_t*>(px + static_cast<size_t>(y) * stride);
    uint8_t* out = rgb_.data() + 3 * static_cast<size_t>(y) * width_;
    for (int x = 0; x < width_; ++x) {
      out[3 * x] = static_cast<uint8_t>(in[x] >> 16);
      out[3 * x + 1] = static_cast<uint8_t>(in[x] >> 8);
      out[3 * x + 2] = static_cast<uint8_t>(in[x]);
    }
  }
  cairo_surface_destroy(s);
  return rgb_;
}

void VideoFrames3d::writePng(const std::string& path) const {
  Image img;
  img.width = width_;
  img.height = height_;
  img.rgb = rgb_;
  render3d::writePng(img, path);
}

}  // namespace grtc::render3d
