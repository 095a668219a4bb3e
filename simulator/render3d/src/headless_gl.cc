#include "grtc/render3d/headless_gl.h"

#include <EGL/egl.h>
#include <EGL/eglext.h>
#include <GL/osmesa.h>
#include <dlfcn.h>
#include <fmt/format.h>

#include <cstdlib>
#include <vector>

namespace grtc::render3d {
namespace {

using GetStringFn = const GLubyte* (*)(GLenum);

// Opened local while we try it: MuJoCo's GL loader takes the first
// GetProcAddress it finds among the global symbols (EGL before OSMesa), so a
// library that failed must stay out of its sight.
void* openLibrary(const char* soname, const char* package, std::string& why) {
  void* h = dlopen(soname, RTLD_NOW | RTLD_LOCAL);
  if (!h) why = fmt::format("{} not found (Debian package {})", soname, package);
  return h;
}

// Once its context is current, MuJoCo must find the library's entry points.
void makeGlobal(const char* soname) { dlopen(soname, RTLD_NOW | RTLD_NOLOAD | RTLD_GLOBAL); }

template <typename Fn>
Fn symbol(void* lib, const char* name) {
  return reinterpret_cast<Fn>(dlsym(lib, name));
}

std::string rendererOf(GetStringFn get_string) {
  if (!get_string) return "unknown renderer";
  const GLubyte* r = get_string(GL_RENDERER);
  return r ? reinterpret_cast<const char*>(r) : "unknown renderer";
}

const char* eglErrorName(EGLint e) {
  switch (e) {
    case EGL_NOT_INITIALIZED: return "EGL_NOT_INITIALIZED";
    case EGL_BAD_ALLOC: return "EGL_BAD_ALLOC";
    case EGL_BAD_CONFIG: return "EGL_BAD_CONFIG";
    case EGL_BAD_DISPLAY: return "EGL_BAD_DISPLAY";
    case EGL_BAD_MATCH: return "EGL_BAD_MATCH";
    case EGL_BAD_PARAMETER: return "EGL_BAD_PARAMETER";
    default: return "EGL error";
  }
}

class EglContext final : public HeadlessGl {
 public:
  // Returns null and says why when the platform or a context is missing.
  static std::unique_ptr<HeadlessGl> make(std::string& why) {
    void* lib = openLibrary("libEGL.so.1", "libegl1", why);
    if (!lib) return nullptr;
    auto ctx = std::unique_ptr<EglContext>(new EglContext(lib));
    if (!ctx->init(why)) return nullptr;
    makeGlobal("libEGL.so.1");
    return ctx;
  }
  ~EglContext() override {
    if (display_ != EGL_NO_DISPLAY) {
      make_current_(display_, EGL_NO_SURFACE, EGL_NO_SURFACE, EGL_NO_CONTEXT);
      if (context_ != EGL_NO_CONTEXT) destroy_context_(display_, context_);
      terminate_(display_);
    }
  }
  std::string describe() const override { return "EGL surfaceless (" + renderer_ + ")"; }

 private:
  explicit EglContext(void* lib) : lib_(lib) {}

  bool init(std::string& why) {
    auto get_proc = symbol<PFNEGLGETPROCADDRESSPROC>(lib_, "eglGetProcAddress");
    auto get_error = symbol<PFNEGLGETERRORPROC>(lib_, "eglGetError");
    auto initialize = symbol<PFNEGLINITIALIZEPROC>(lib_, "eglInitialize");
    auto choose_config = symbol<PFNEGLCHOOSECONFIGPROC>(lib_, "eglChooseConfig");
    auto bind_api = symbol<PFNEGLBINDAPIPROC>(lib_, "eglBindAPI");
    auto create_context = symbol<PFNEGLCREATECONTEXTPROC>(lib_, "eglCreateContext");
    make_current_ = symbol<PFNEGLMAKECURRENTPROC>(lib_, "eglMakeCurrent");
    destroy_context_ = symbol<PFNEGLDESTROYCONTEXTPROC>(lib_, "eglDestroyContext");
    terminate_ = symbol<PFNEGLTERMINATEPROC>(lib_, "eglTerminate");
    if (!get_proc || !get_error || !initialize || !choose_config || !bind_api || !create_context || !make_current_ ||
        !destroy_context_ || !terminate_) {
      why = "libEGL.so.1 lacks EGL 1.4 entry points";
      return false;
    }
    auto platform_display =
        reinterpret_cast<PFNEGLGETPLATFORMDISPLAYEXTPROC>(get_proc("eglGetPlatformDisplayEXT"));
    if (!platform_display) {
      why = "EGL has no eglGetPlatformDisplayEXT (EGL_EXT_platform_base)";
      return false;
    }
    // Mesa prints its driver warnings on stderr; our message says what failed.
    setenv("EGL_LOG_LEVEL", "fatal", /*overwrite=*/0);
    EGLDisplay d = platform_display(EGL_PLATFORM_SURFACELESS_MESA, EGL_DEFAULT_DISPLAY, nullptr);
    EGLint major = 0, minor = 0;
    if (d == EGL_NO_DISPLAY || !initialize(d, &major, &minor)) {
      // Mesa's EGL vendor library or its software driver (swrast_dri.so) is missing.
      why = fmt::format("no surfaceless EGL display ({}; Debian packages libegl-mesa0 and libgl1-mesa-dri)",
                        eglErrorName(get_error()));
      return false;
    }
    display_ = d;
    // MuJoCo renders into its own framebuffer object: no surface needed.
    const EGLint attributes[] = {EGL_RED_SIZE,        8, EGL_GREEN_SIZE, 8, EGL_BLUE_SIZE, 8, EGL_DEPTH_SIZE, 24,
                                 EGL_SURFACE_TYPE, EGL_PBUFFER_BIT,  // the default, a window, does not exist here
                                 EGL_RENDERABLE_TYPE, EGL_OPENGL_BIT, EGL_NONE};
    EGLConfig config = nullptr;
    EGLint count = 0;
    if (!choose_config(display_, attributes, &config, 1, &count) || count < 1) {
      why = "EGL offers no desktop OpenGL configuration with 8-bit colour and a depth buffer";
      return false;
    }
    if (!bind_api(EGL_OPENGL_API)) {
      why = "EGL cannot bind desktop OpenGL";
      return false;
    }
    context_ = create_context(display_, config, EGL_NO_CONTEXT, nullptr);
    if (context_ == EGL_NO_CONTEXT) {
      why = fmt::format("eglCreateContext failed ({})", eglErrorName(get_error()));
      return false;
    }
    if (!make_current_(display_, EGL_NO_SURFACE, EGL_NO_SURFACE, context_)) {
      why = fmt::format("eglMakeCurrent without a surface failed ({})", eglErrorName(get_error()));
      return false;
    }
    renderer_ = rendererOf(reinterpret_cast<GetStringFn>(get_proc("glGetString")));
    return true;
  }

  void* lib_;  // never closed: MuJoCo keeps the GL entry points it loaded from it
  EGLDisplay display_ = EGL_NO_DISPLAY;
  EGLContext context_ = EGL_NO_CONTEXT;
  PFNEGLMAKECURRENTPROC make_current_ = nullptr;
  PFNEGLDESTROYCONTEXTPROC destroy_context_ = nullptr;
  PFNEGLTERMINATEPROC terminate_ = nullptr;
  std::string renderer_;
};

class OsMesaContext final : public HeadlessGl {
 public:
  static std::unique_ptr<HeadlessGl> make(std::string& why) {
    void* lib = openLibrary("libOSMesa.so.8", "libosmesa6", why);
    if (!lib) return nullptr;
    auto create = symbol<OSMesaContext (*)(GLenum, GLint, GLint, GLint, OSMesaContext)>(lib, "OSMesaCreateContextExt");
    auto make_current = symbol<GLboolean (*)(OSMesaContext, void*, GLenum, GLsizei, GLsizei)>(lib, "OSMesaMakeCurrent");
    auto destroy = symbol<void (*)(OSMesaContext)>(lib, "OSMesaDestroyContext");
    auto get_proc = symbol<OSMESAproc (*)(const char*)>(lib, "OSMesaGetProcAddress");
    if (!create || !make_current || !destroy || !get_proc) {
      why = "libOSMesa.so.8 lacks OSMesaCreateContextExt or OSMesaMakeCurrent";
      return nullptr;
    }
    OSMesaContext c = create(OSMESA_RGBA, 24, 8, 0, nullptr);
    if (!c) {
      why = "OSMesaCreateContextExt failed";
      return nullptr;
    }
    auto ctx = std::unique_ptr<OsMesaContext>(new OsMesaContext(c, destroy));
    // MuJoCo draws into its own framebuffer object; this buffer only has to exist.
    if (!make_current(c, ctx->buffer_.data(), GL_UNSIGNED_BYTE, kSide, kSide)) {
      why = "OSMesaMakeCurrent failed";
      return nullptr;
    }
    ctx->renderer_ = rendererOf(reinterpret_cast<GetStringFn>(get_proc("glGetString")));
    makeGlobal("libOSMesa.so.8");
    return ctx;
  }
  ~OsMesaContext() override { destroy_(context_); }
  std::string describe() const override { return "OSMesa (" + renderer_ + ")"; }

 private:
  static constexpr int kSide = 16;
  OsMesaContext(OSMesaContext c, void (*destroy)(OSMesaContext))
      : context_(c), destroy_(destroy), buffer_(4 * kSide * kSide) {}
  OSMesaContext context_;
  void (*destroy_)(OSMesaContext);
  std::vector<unsigned char> buffer_;
  std::string renderer_;
};

}  // namespace

std::unique_ptr<HeadlessGl> HeadlessGl::create() {
  const char* env = std::getenv("GRTC_GL");
  const std::string choice = env && *env ? env : "auto";
  if (choice != "auto" && choice != "egl" && choice != "osmesa")
    throw InputError(fmt::format("GRTC_GL '{}': expected auto, egl or osmesa", choice));
  std::string failures;
  auto note = [&failures](const char* backend, const std::string& why) {
    failures += fmt::format("{}{}: {}", failures.empty() ? "" : "; ", backend, why);
  };
  if (choice != "osmesa") {
    std::string why;
    if (auto c = EglContext::make(why)) return c;
    note("EGL", why);
  }
  if (choice != "egl") {
    std::string why;
    if (auto c = OsMesaContext::make(why)) return c;
    note("OSMesa", why);
  }
  throw GlUnavailable(fmt::format("no GL context for the 3D view (GRTC_GL={}): {}", choice, failures));
}

}  // namespace grtc::render3d
