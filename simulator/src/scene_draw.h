// The scene picture's drawing (scene_render.cc) for the other surfaces that
// show it: video frames (frame_render.cc). Internal to grtc_sim.
#pragma once

#include <cairo.h>

#include <array>
#include <string>

#include "grtc/sim/scene_render.h"

namespace grtc::sim::detail {

/// renderScene's whole picture on `cr`; `world`'s geom poses must be current
/// (mj_forward after a restore).
void drawScene(cairo_t* cr, const RenderView& view, const World& world, const RenderOptions& opts);
/// The picture's width and height in device units.
std::array<double, 2> pictureSize(const RenderView& view);
/// The world region in device units {left, top, right, bottom}.
std::array<double, 4> worldRect(const RenderView& view);
/// Throws InputError "<what>: cannot write (<cairo's reason>)" unless success.
void checkCairo(cairo_status_t status, const std::string& what);
/// Throws InputError "<what>: empty view" for a view with no area.
void checkView(const RenderView& view, const std::string& what);

}  // namespace grtc::sim::detail
