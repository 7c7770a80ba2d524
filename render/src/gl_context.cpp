// OSMesa and EGL-surfaceless contexts behind GlContext (gl_context.hpp).
#include "trackgrasp/render/gl_context.hpp"

#include <EGL/egl.h>
#include <EGL/eglext.h>
#include <GL/osmesa.h>

#include <cstdio>
#include <cstring>
#include <string>
#include <vector>

#include "gl_api.hpp"
#include "trackgrasp/core/error.hpp"

namespace trackgrasp::render {

std::string_view gl_backend_name(GlBackend backend) {
  return backend == GlBackend::kEgl ? "egl" : "osmesa";
}

GlBackend parse_gl_backend(std::string_view text, const std::string& source) {
  if (text == "osmesa") return GlBackend::kOsmesa;
  if (text == "egl") return GlBackend::kEgl;
  throw core::Error(source, std::string(text), "expected osmesa or egl");
}

namespace detail {

void GlApi::load(const GlContext& context) {
#define TRACKGRASP_GL_LOAD_V11(name)                                         \
  name = reinterpret_cast<decltype(name)>(context.proc_address("gl" #name)); \
  if (name == nullptr) missing("gl" #name);
#define TRACKGRASP_GL_LOAD_EXT(NAME, name) TRACKGRASP_GL_LOAD_V11(name)
  const auto missing = [&](const char* fn) {
    throw core::Error("--gl", std::string(gl_backend_name(context.backend())),
                      std::string("the driver lacks ") + fn + " (expected OpenGL 3.0 or newer)");
  };
  TRACKGRASP_GL_FUNCTIONS(TRACKGRASP_GL_LOAD_V11, TRACKGRASP_GL_LOAD_EXT)
#undef TRACKGRASP_GL_LOAD_V11
#undef TRACKGRASP_GL_LOAD_EXT
}

}  // namespace detail

void GlContext::query_info() {
  const auto get_string = reinterpret_cast<decltype(&::glGetString)>(proc_address("glGetString"));
  const auto get_integer =
      reinterpret_cast<decltype(&::glGetIntegerv)>(proc_address("glGetIntegerv"));
  if (get_string == nullptr || get_integer == nullptr)
    throw core::Error("--gl", std::string(gl_backend_name(backend_)),
                      "cannot reach glGetString through the backend's GetProcAddress");
  const auto str = [&](GLenum what) {
    const auto* s = reinterpret_cast<const char*>(get_string(what));
    return std::string(s != nullptr ? s : "");
  };
  info_.vendor = str(GL_VENDOR);
  info_.renderer = str(GL_RENDERER);
  info_.version = str(GL_VERSION);
  info_.glsl_version = str(GL_SHADING_LANGUAGE_VERSION);
  // GL_MAJOR_VERSION exists from 3.0 on; parse the string so that a 2.x context reads as such.
  int major = 0, minor = 0;
  if (std::sscanf(info_.version.c_str(), "%d.%d", &major, &minor) != 2) major = minor = 0;
  info_.major = major;
  info_.minor = minor;
  if (major < 3)
    throw core::Error("--gl", std::string(gl_backend_name(backend_)),
                      "got OpenGL '" + info_.version + "' from '" + info_.renderer +
                          "' (expected OpenGL 3.0 or newer)");
}

namespace {

// ---- OSMesa ------------------------------------------------------------------------------

class OsmesaContext final : public GlContext {
 public:
  OsmesaContext() : GlContext(GlBackend::kOsmesa) {
    // A compatibility profile (the default) of the highest version Mesa offers; no depth or
    // stencil in OSMesa's own buffer: the renderer draws into its framebuffer object.
    // clang-format off
    const int attribs[] = {OSMESA_FORMAT, OSMESA_RGBA,
                           OSMESA_DEPTH_BITS, 0,
                           OSMESA_STENCIL_BITS, 0,
                           OSMESA_PROFILE, OSMESA_COMPAT_PROFILE,
                           OSMESA_CONTEXT_MAJOR_VERSION, 3,
                           OSMESA_CONTEXT_MINOR_VERSION, 0,
                           0};
    // clang-format on
    ctx_ = OSMesaCreateContextAttribs(attribs, nullptr);
    if (ctx_ == nullptr)
      throw core::Error("--gl", "osmesa",
                        "OSMesaCreateContextAttribs failed (expected Mesa's OSMesa with GL 3.0)");
    try {
      make_current();
      query_info();
    } catch (...) {
      OSMesaDestroyContext(ctx_);
      throw;
    }
  }
  ~OsmesaContext() override {
    if (OSMesaGetCurrentContext() == ctx_)
      OSMesaMakeCurrent(nullptr, nullptr, GL_UNSIGNED_BYTE, 0, 0);
    OSMesaDestroyContext(ctx_);
  }
  void make_current() override {
    // OSMesa needs a client colour buffer to be current; a 1x1 one is enough because all
    // drawing goes to the renderer's framebuffer object.
    if (OSMesaMakeCurrent(ctx_, pixel_, GL_UNSIGNED_BYTE, 1, 1) != GL_TRUE)
      throw core::Error("--gl", "osmesa", "OSMesaMakeCurrent failed");
  }
  GlProc proc_address(const char* name) const override {
    return reinterpret_cast<GlProc>(OSMesaGetProcAddress(name));
  }

 private:
  OSMesaContext ctx_ = nullptr;
  unsigned char pixel_[4] = {0, 0, 0, 0};
};

// ---- EGL, surfaceless platform -------------------------------------------------------------

bool has_extension(const char* list, const char* name) {
  if (list == nullptr) return false;
  const std::size_t n = std::strlen(name);
  for (const char* p = list; (p = std::strstr(p, name)) != nullptr; p += n)
    if ((p == list || p[-1] == ' ') && (p[n] == ' ' || p[n] == '\0')) return true;
  return false;
}

std::string egl_error_text(EGLint e) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "EGL error 0x%04X", static_cast<unsigned>(e));
  return buf;
}

class EglContext final : public GlContext {
 public:
  EglContext() : GlContext(GlBackend::kEgl) {
    const char* client = eglQueryString(EGL_NO_DISPLAY, EGL_EXTENSIONS);
    if (!has_extension(client, "EGL_MESA_platform_surfaceless") ||
        !has_extension(client, "EGL_EXT_platform_base"))
      fail("this EGL lacks EGL_MESA_platform_surfaceless (expected Mesa's libEGL)");
    const auto get_platform_display = reinterpret_cast<PFNEGLGETPLATFORMDISPLAYEXTPROC>(
        eglGetProcAddress("eglGetPlatformDisplayEXT"));
    if (get_platform_display == nullptr) fail("eglGetPlatformDisplayEXT is missing");
    dpy_ = get_platform_display(EGL_PLATFORM_SURFACELESS_MESA, EGL_DEFAULT_DISPLAY, nullptr);
    if (dpy_ == EGL_NO_DISPLAY) fail("eglGetPlatformDisplayEXT(surfaceless) gave no display");
    EGLint major = 0, minor = 0;
    if (eglInitialize(dpy_, &major, &minor) != EGL_TRUE)
      fail("eglInitialize failed: " + egl_error_text(eglGetError()));
    const char* exts = eglQueryString(dpy_, EGL_EXTENSIONS);
    if (!has_extension(exts, "EGL_KHR_surfaceless_context"))
      fail("the display lacks EGL_KHR_surfaceless_context");
    if (eglBindAPI(EGL_OPENGL_API) != EGL_TRUE) fail("eglBindAPI(EGL_OPENGL_API) failed");

    EGLConfig config = nullptr;  // EGL_NO_CONFIG_KHR
    if (!has_extension(exts, "EGL_KHR_no_config_context")) {
      const EGLint want[] = {EGL_RENDERABLE_TYPE, EGL_OPENGL_BIT, EGL_SURFACE_TYPE, EGL_PBUFFER_BIT,
                             EGL_NONE};
      EGLint count = 0;
      if (eglChooseConfig(dpy_, want, &config, 1, &count) != EGL_TRUE || count < 1)
        fail("no EGL config renders OpenGL");
    }
    // clang-format off
    const EGLint attribs[] = {EGL_CONTEXT_MAJOR_VERSION, 3,
                              EGL_CONTEXT_MINOR_VERSION, 0,
                              EGL_CONTEXT_OPENGL_PROFILE_MASK,
                              EGL_CONTEXT_OPENGL_COMPATIBILITY_PROFILE_BIT,
                              EGL_NONE};
    // clang-format on
    ctx_ = eglCreateContext(dpy_, config, EGL_NO_CONTEXT, attribs);
    if (ctx_ == EGL_NO_CONTEXT)
      fail("eglCreateContext(OpenGL 3.0 compatibility) failed: " + egl_error_text(eglGetError()));
    try {
      make_current();
      query_info();
    } catch (...) {
      eglMakeCurrent(dpy_, EGL_NO_SURFACE, EGL_NO_SURFACE, EGL_NO_CONTEXT);
      eglDestroyContext(dpy_, ctx_);
      throw;
    }
  }
  ~EglContext() override {
    if (eglGetCurrentContext() == ctx_)
      eglMakeCurrent(dpy_, EGL_NO_SURFACE, EGL_NO_SURFACE, EGL_NO_CONTEXT);
    eglDestroyContext(dpy_, ctx_);
    // No eglTerminate: the surfaceless display is one per process and other contexts (another
    // Renderer) may still use it; Mesa releases it at exit.
  }
  void make_current() override {
    if (eglMakeCurrent(dpy_, EGL_NO_SURFACE, EGL_NO_SURFACE, ctx_) != EGL_TRUE)
      fail("eglMakeCurrent(surfaceless) failed: " + egl_error_text(eglGetError()));
  }
  GlProc proc_address(const char* name) const override {
    return reinterpret_cast<GlProc>(eglGetProcAddress(name));
  }

 private:
  [[noreturn]] static void fail(const std::string& why) { throw core::Error("--gl", "egl", why); }
  EGLDisplay dpy_ = EGL_NO_DISPLAY;
  EGLContext ctx_ = EGL_NO_CONTEXT;
};

}  // namespace

std::unique_ptr<GlContext> GlContext::create(GlBackend backend) {
  if (backend == GlBackend::kEgl) return std::make_unique<EglContext>();
  return std::make_unique<OsmesaContext>();
}

}  // namespace trackgrasp::render
