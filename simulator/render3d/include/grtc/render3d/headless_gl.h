// A GL context without a display, for MuJoCo's offscreen renderer.
//
// Two Mesa back-ends, both software (llvmpipe) on a machine without a GPU:
// EGL on the surfaceless platform (EGL_PLATFORM_SURFACELESS_MESA: libegl1,
// libegl-mesa0) and OSMesa (libosmesa6). The libraries are opened at run time
// (dlopen), so a machine without them still runs everything but the 3D view,
// and the failure is a one-line message naming the missing part rather than a
// loader error at start. GRTC_GL chooses: "auto" (default: EGL, else OSMesa),
// "egl" or "osmesa" (docs/scenes.md, "3D pictures").
#pragma once

#include <memory>
#include <string>

#include "grtc/common/errors.h"

namespace grtc::render3d {

/// No GL context could be made; the message names what failed or is missing.
/// An InputError so that tools map it to exit code 2 (the machine lacks
/// something the user can install).
class GlUnavailable : public InputError {
 public:
  using InputError::InputError;
};

class HeadlessGl {
 public:
  /// Makes a context current on this thread, per GRTC_GL. Throws
  /// GlUnavailable (every back-end tried and why it failed) or InputError
  /// for a GRTC_GL value it does not know.
  static std::unique_ptr<HeadlessGl> create();
  virtual ~HeadlessGl() = default;
  /// "EGL surfaceless (llvmpipe ...)" or "OSMesa (...)": back-end and renderer.
  virtual std::string describe() const = 0;
};

}  // namespace grtc::render3d
