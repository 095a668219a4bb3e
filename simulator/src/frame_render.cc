// Video frames: the scene picture (scene_draw.h) on one reused cairo image,
// handed out as packed RGB bytes (what ffmpeg's rawvideo rgb24 reads).
#include <cairo.h>

#include <cmath>
#include <memory>

#include "grtc/sim/scene_render.h"
#include "scene_draw.h"

namespace grtc::sim {

struct FrameRenderer::Impl {
  Impl(std::shared_ptr<const Scene> scene, const RenderView& v)
      : view(v), world(std::move(scene)), surface(nullptr, cairo_surface_destroy) {}
  RenderView view;
  World world;  // scratch: restored to each state drawn
  std::unique_ptr<cairo_surface_t, decltype(&cairo_surface_destroy)> surface;
  int w = 0, h = 0;
  std::vector<uint8_t> rgb;
};

FrameRenderer::FrameRenderer(std::shared_ptr<const Scene> scene, const RenderView& view)
    : impl_(std::make_unique<Impl>(std::move(scene), view)) {
  detail::checkView(view, "video");
  const auto [w, h] = detail::pictureSize(view);
  impl_->w = 2 * static_cast<int>(std::ceil(w / 2));
  impl_->h = 2 * static_cast<int>(std::ceil(h / 2));
  impl_->surface.reset(cairo_image_surface_create(CAIRO_FORMAT_ARGB32, impl_->w, impl_->h));
  detail::checkCairo(cairo_surface_status(impl_->surface.get()), "video frame");
  impl_->rgb.resize(static_cast<size_t>(impl_->w) * static_cast<size_t>(impl_->h) * 3);
}

FrameRenderer::~FrameRenderer() = default;
int FrameRenderer::width() const { return impl_->w; }
int FrameRenderer::height() const { return impl_->h; }

std::array<int, 4> FrameRenderer::worldBox() const {
  const auto [l, t, r, b] = detail::worldRect(impl_->view);
  return {static_cast<int>(std::ceil(l)), static_cast<int>(std::ceil(t)), static_cast<int>(std::floor(r)),
          static_cast<int>(std::floor(b))};
}

const std::vector<uint8_t>& FrameRenderer::render(const Snapshot& state, const RenderOptions& opts) {
  World& world = impl_->world;
  world.restore(state);
  world.checkState();  // geom poses for the restored state
  cairo_surface_t* surface = impl_->surface.get();
  {
    std::unique_ptr<cairo_t, decltype(&cairo_destroy)> cr(cairo_create(surface), cairo_destroy);
    detail::drawScene(cr.get(), impl_->view, world, opts);
    detail::checkCairo(cairo_status(cr.get()), "video frame");
  }
  cairo_surface_flush(surface);
  // ARGB32 is one native-endian word per pixel; the background is opaque,
  // so there is no premultiplied alpha to undo.
  const unsigned char* data = cairo_image_surface_get_data(surface);
  const int stride = cairo_image_surface_get_stride(surface);
  uint8_t* out = impl_->rgb.data();
  for (int y = 0; y < impl_->h; ++y) {
    const auto* row = reinterpret_cast<const uint32_t*>(data + static_cast<ptrdiff_t>(y) * stride);
    for (int x = 0; x < impl_->w; ++x) {
      const uint32_t px = row[x];
      *out++ = static_cast<uint8_t>(px >> 16);
      *out++ = static_cast<uint8_t>(px >> 8);
      *out++ = static_cast<uint8_t>(px);
    }
  }
  return impl_->rgb;
}

void FrameRenderer::writePng(const std::string& path) const {
  detail::checkCairo(cairo_surface_write_to_png(impl_->surface.get(), path.c_str()), path);
}

}  // namespace grtc::sim
