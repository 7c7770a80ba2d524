#pragma once
// The GL entry points the renderer uses, loaded through GlContext::proc_address (private).
//
// Every function is a member pointer named after the GL function without its "gl" prefix
// (gl.Clear(...), gl.DrawArrays(...)). Nothing here links against libGL's exported symbols
// (gl_context.hpp says why): the types come from the headers, the addresses from the context.
#include <GL/gl.h>
#include <GL/glext.h>

#include "trackgrasp/render/gl_context.hpp"

namespace trackgrasp::render::detail {

// clang-format off
// V11(name): OpenGL 1.0/1.1, declared by <GL/gl.h> itself; EXT(NAME, name): later versions,
// whose pointer types PFNGL<NAME>PROC <GL/glext.h> always defines.
#define TRACKGRASP_GL_FUNCTIONS(V11, EXT)                                                             \
  V11(GetString) V11(GetIntegerv) V11(GetError) V11(Finish) V11(Flush) V11(Clear)               \
  V11(ClearColor) V11(ClearDepth) V11(ClearStencil) V11(Enable) V11(Disable) V11(Viewport)      \
  V11(Scissor) V11(DepthFunc) V11(DepthMask) V11(ColorMask) V11(BlendFunc) V11(StencilFunc)     \
  V11(StencilOp) V11(StencilMask) V11(PolygonOffset) V11(ReadPixels) V11(PixelStorei)           \
  V11(ReadBuffer) V11(DrawBuffer) V11(GenTextures) V11(BindTexture) V11(TexImage2D)             \
  V11(TexParameteri) V11(DeleteTextures) V11(DrawArrays) V11(DrawElements) V11(CullFace)        \
  V11(FrontFace) V11(GetTexImage)                                                               \
  EXT(ACTIVETEXTURE, ActiveTexture) EXT(GENBUFFERS, GenBuffers) EXT(BINDBUFFER, BindBuffer)     \
  EXT(BUFFERDATA, BufferData) EXT(DELETEBUFFERS, DeleteBuffers)                                 \
  EXT(CREATESHADER, CreateShader) EXT(SHADERSOURCE, ShaderSource)                               \
  EXT(COMPILESHADER, CompileShader) EXT(GETSHADERIV, GetShaderiv)                               \
  EXT(GETSHADERINFOLOG, GetShaderInfoLog) EXT(CREATEPROGRAM, CreateProgram)                     \
  EXT(ATTACHSHADER, AttachShader) EXT(LINKPROGRAM, LinkProgram)                                 \
  EXT(GETPROGRAMIV, GetProgramiv) EXT(GETPROGRAMINFOLOG, GetProgramInfoLog)                     \
  EXT(USEPROGRAM, UseProgram) EXT(GETUNIFORMLOCATION, GetUniformLocation)                       \
  EXT(UNIFORMMATRIX4FV, UniformMatrix4fv) EXT(UNIFORM1I, Uniform1i) EXT(UNIFORM1F, Uniform1f)   \
  EXT(UNIFORM2F, Uniform2f) EXT(UNIFORM3F, Uniform3f) EXT(UNIFORM4F, Uniform4f)                 \
  EXT(ENABLEVERTEXATTRIBARRAY, EnableVertexAttribArray)                                         \
  EXT(VERTEXATTRIBPOINTER, VertexAttribPointer) EXT(BINDATTRIBLOCATION, BindAttribLocation)     \
  EXT(DELETESHADER, DeleteShader) EXT(DELETEPROGRAM, DeleteProgram)                             \
  EXT(DETACHSHADER, DetachShader) EXT(GENFRAMEBUFFERS, GenFramebuffers)                         \
  EXT(BINDFRAMEBUFFER, BindFramebuffer) EXT(FRAMEBUFFERRENDERBUFFER, FramebufferRenderbuffer)   \
  EXT(CHECKFRAMEBUFFERSTATUS, CheckFramebufferStatus) EXT(GENRENDERBUFFERS, GenRenderbuffers)   \
  EXT(BINDRENDERBUFFER, BindRenderbuffer) EXT(RENDERBUFFERSTORAGE, RenderbufferStorage)         \
  EXT(RENDERBUFFERSTORAGEMULTISAMPLE, RenderbufferStorageMultisample)                           \
  EXT(BLITFRAMEBUFFER, BlitFramebuffer) EXT(DELETEFRAMEBUFFERS, DeleteFramebuffers)             \
  EXT(DELETERENDERBUFFERS, DeleteRenderbuffers) EXT(GENERATEMIPMAP, GenerateMipmap)             \
  EXT(GENVERTEXARRAYS, GenVertexArrays) EXT(BINDVERTEXARRAY, BindVertexArray)                   \
  EXT(DELETEVERTEXARRAYS, DeleteVertexArrays)
// clang-format on

struct GlApi {
#define TRACKGRASP_GL_DECLARE_V11(name) decltype(&::gl##name) name = nullptr;
#define TRACKGRASP_GL_DECLARE_EXT(NAME, name) PFNGL##NAME##PROC name = nullptr;
  TRACKGRASP_GL_FUNCTIONS(TRACKGRASP_GL_DECLARE_V11, TRACKGRASP_GL_DECLARE_EXT)
#undef TRACKGRASP_GL_DECLARE_V11
#undef TRACKGRASP_GL_DECLARE_EXT

  /// Loads every pointer from `context` (current or not). Throws core::Error("--gl", backend,
  /// "the driver lacks glXxx") when one is missing.
  void load(const GlContext& context);
};

}  // namespace trackgrasp::render::detail
