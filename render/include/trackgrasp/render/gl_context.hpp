#pragma once
// An off-screen OpenGL context behind one small interface (DESIGN §5), so that the same drawing
// code runs on either backend:
//  - kOsmesa: Mesa's OSMesa (llvmpipe in software; removed from Mesa 25.1 on);
//  - kEgl:    EGL on the EGL_MESA_platform_surfaceless platform with a surfaceless context
//             (EGL_KHR_surfaceless_context): no window, no pbuffer; the renderer draws into its
//             own framebuffer object. On a machine without a GPU Mesa picks llvmpipe here too.
//
//     auto ctx = GlContext::create(GlBackend::kEgl);   // throws core::Error("--gl", "egl", ...)
//     ctx->make_current();                              // before any GL call on this thread
//     auto clear = reinterpret_cast<void (*)(unsigned)>(ctx->proc_address("glClear"));
//     std::cout << ctx->info().renderer;                // "llvmpipe (LLVM 15.0.6, 256 bits)"
//
// Contract: a context is used from one thread at a time, and make_current() is called before
// drawing whenever another context may have been made current on that thread since (two
// contexts, even of different backends, may live in one process). GL entry points are reached
// only through proc_address() (OSMesaGetProcAddress / eglGetProcAddress), never through libGL's
// exported symbols, so the two backends' dispatch never gets mixed up.
// What a context offers: a compatibility-profile context of GL ≥ 3.0 (framebuffer objects,
// GLSL 1.30, multisampled renderbuffers); create() refuses anything less with an Error.
#include <memory>
#include <string>
#include <string_view>

#include "trackgrasp/render/render_params.hpp"

namespace trackgrasp::render {

/// "osmesa" or "egl".
std::string_view gl_backend_name(GlBackend backend);
/// Parses "osmesa" / "egl"; throws core::Error(source, text, "expected osmesa or egl").
GlBackend parse_gl_backend(std::string_view text, const std::string& source);

/// What the driver says about itself (glGetString), for logs, the README and the bench JSON.
struct GlInfo {
  std::string vendor;
  std::string renderer;  // e.g. "llvmpipe (LLVM 15.0.6, 256 bits)"
  std::string version;   // e.g. "4.5 (Compatibility Profile) Mesa 22.3.6"
  std::string glsl_version;
  int major = 0;
  int minor = 0;
};

using GlProc = void (*)();

class GlContext {
 public:
  /// Creates and makes current a context of `backend`. Throws core::Error("--gl",
  /// backend name, reason) when the backend is unavailable or offers less than GL 3.0.
  static std::unique_ptr<GlContext> create(GlBackend backend);

  virtual ~GlContext() = default;
  GlContext(const GlContext&) = delete;
  GlContext& operator=(const GlContext&) = delete;

  /// Makes this context current on the calling thread.
  virtual void make_current() = 0;
  /// The address of a GL entry point ("glDrawArrays"), or nullptr when the driver lacks it.
  virtual GlProc proc_address(const char* name) const = 0;

  GlBackend backend() const { return backend_; }
  const GlInfo& info() const { return info_; }

 protected:
  explicit GlContext(GlBackend backend) : backend_(backend) {}
  /// Reads GL_VENDOR/RENDERER/VERSION through proc_address; the context must be current.
  void query_info();

 private:
  GlBackend backend_;
  GlInfo info_;
};

}  // namespace trackgrasp::render
