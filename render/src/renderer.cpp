// The renderer (renderer.hpp): GL resources, the draw passes, read-back, distortion, sensor.
//
// Both cameras share one framebuffer (MSAA or not), side by side, one viewport each.
//   0. Once (and again when the static layers change): the static background — table, ties and
//      rails (shadow receivers: stencil := 1) and the floor (stencil := 0) — into a framebuffer
//      of its own. The cameras are fixed, so this is the same every cycle.
//   Every cycle:
//   1. one blit restores colour, depth and stencil of the background;
//   2. the moving things (train, arm, gripper), the markers and the chessboard: stencil := 0
//      where visible;
//   3. shadows: coarse stand-ins of the train and arm flattened onto the table plane by the
//      point light's projection matrix, no depth test, drawn only where stencil = 1 and then
//      stencil := 2, so each receiver pixel is darkened once, to ambient / (ambient + diffuse ·
//      l_z) of its value (the light's direct term removed: the table in the occluder's shadow).
// Then the MSAA resolve, one glReadPixels per camera straight into the caller's view (no row
// flip: projection.hpp), the optional distortion remap, the sensor. With regions (renderer.hpp,
// "Regions") steps 1–3, the resolve, the read-back and the sensor cover only each camera's
// region (a scissor, the viewport unchanged), and the moving meshes' parts that cannot reach it
// are not drawn (DrawPass::may_reach).
// Why it is built this way (llvmpipe's cost model): render/README.md.
#include "trackgrasp/render/renderer.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <memory>
#include <mutex>
#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>
#include <optional>
#include <string>
#include <tuple>
#include <vector>

#include "gl_api.hpp"
#include "meshes.hpp"
#include "textures.hpp"
#include "trackgrasp/core/error.hpp"
#include "trackgrasp/render/projection.hpp"

namespace trackgrasp::render {

using detail::MeshBuilder;
using detail::Vertex;

namespace {

constexpr int kMinSide = 8;
constexpr int kMaxSide = 4096;
constexpr double kTableTexturePeriodM = 0.40;  // one tile of the table texture
constexpr double kTrainTexturePeriodM = 0.08;  // one tile of the livery: 2 cm panels

constexpr const char* kVertexShader = R"(#version 130
uniform mat4 u_clip;   // clip from W (projection.hpp)
uniform mat4 u_model;  // W from the mesh; projective for the shadow pass
in vec3 a_pos;
in vec3 a_normal;
in vec2 a_uv;
in float a_albedo;
out vec3 v_pW;
out vec3 v_nW;
out vec2 v_uv;
out float v_albedo;
void main() {
  vec4 pw = u_model * vec4(a_pos, 1.0);
  v_pW = pw.xyz / pw.w;
  v_nW = mat3(u_model) * a_normal;
  v_uv = a_uv;
  v_albedo = a_albedo;
  gl_Position = u_clip * pw;
}
)";

// One source, five programs (SHADING below): llvmpipe runs both sides of a branch on a
// uniform, so an untextured object would still pay for the texture fetch.
//   0 lit and textured   albedo · texture · (ambient + diffuse · max(n·l, 0))
//   1 lit, no texture    albedo · (ambient + diffuse · max(n·l, 0))
//   2 unlit              u_flat, or the albedo when u_flat < 0 (flat layers, markers)
//   3 shadow             ambient / (ambient + diffuse · max(l_z, 0)), blended as a factor
//   4 unlit textured     the texture's grey at v_uv as it is (the chessboard)
constexpr const char* kFragmentShader = R"(
uniform float u_flat;
uniform sampler2D u_tex;
uniform float u_tex_amount;  // 0: the albedo alone, 1: albedo times the texture
uniform float u_uv_scale;    // 1 / texture period (metres)
uniform vec3 u_light_W;
uniform float u_ambient;
uniform float u_diffuse;
in vec3 v_pW;
in vec3 v_nW;
in vec2 v_uv;
in float v_albedo;
void main() {
#if SHADING == 2
  gl_FragColor = vec4(u_flat >= 0.0 ? u_flat : v_albedo);
#elif SHADING == 3
  vec3 l = normalize(u_light_W - v_pW);  // on the table plane, normal +z
  gl_FragColor = vec4(u_ambient / max(u_ambient + u_diffuse * max(l.z, 0.0), 1e-3));
#elif SHADING == 4
  gl_FragColor = vec4(texture(u_tex, v_uv).r);
#else
  vec3 l = normalize(u_light_W - v_pW);
  vec3 n = normalize(v_nW);
  float shade = u_ambient + u_diffuse * max(dot(n, l), 0.0);
#if SHADING == 0
  float t = mix(1.0, texture(u_tex, v_uv * u_uv_scale).r, u_tex_amount);
#else
  float t = 1.0;
#endif
  gl_FragColor = vec4(clamp(v_albedo * t * shade, 0.0, 1.0));
#endif
}
)";

bool same_pose(const core::Pose& a, const core::Pose& b) { return a.matrix() == b.matrix(); }

bool same_arm(const world::ArmState& a, const world::ArmState& b) {
  if (a.jaw_opening_m != b.jaw_opening_m || !same_pose(a.X_WT, b.X_WT)) return false;
  for (std::size_t i = 0; i < a.X_WL.size(); ++i)
    if (!same_pose(a.X_WL[i], b.X_WL[i])) return false;
  return true;
}

std::array<float, 16> to_gl(const core::Mat4& M) {  // column-major floats
  std::array<float, 16> f{};
  for (int c = 0; c < 4; ++c)
    for (int r = 0; r < 4; ++r)
      f[static_cast<std::size_t>(c * 4 + r)] = static_cast<float>(M(r, c));
  return f;
}

void check_camera(const core::PinholeCamera& c, int i) {
  const std::string key = "cameras.camera" + std::to_string(i);
  if (c.width < kMinSide || c.width > kMaxSide || c.height < kMinSide || c.height > kMaxSide)
    throw core::Error("render", key + ".image_size",
                      "expected " + std::to_string(kMinSide) + ".." + std::to_string(kMaxSide) +
                          " pixels a side, got " + std::to_string(c.width) + "x" +
                          std::to_string(c.height));
  if (!(std::isfinite(c.fx) && std::isfinite(c.fy) && c.fx > 0 && c.fy > 0 && std::isfinite(c.cx) &&
        std::isfinite(c.cy)))
    throw core::Error("render", key + ".K", "expected finite fx, fy > 0 and finite cx, cy");
}

// What the constructor checks before it makes a context: both cameras, msaa 0..16, near/far.
void check_params(const core::StereoRig& rig, const RenderParams& params) {
  for (int i = 0; i < 2; ++i) check_camera(rig.cameras[static_cast<std::size_t>(i)], i);
  if (params.msaa_samples < 0 || params.msaa_samples > 16)
    throw core::Error("render", "msaa_samples", "expected 0..16");
  clip_from_camera(rig.cameras[0], params.near_m, params.far_m);  // validates near/far
}

// `out` must be a view of camera i's size (stride at least its width).
void check_output(const core::PinholeCamera& cam, std::size_t i,
                  const core::ImageView<std::uint8_t>& out) {
  if (out.data == nullptr || out.width != cam.width || out.height != cam.height ||
      out.stride_bytes < out.width)
    throw core::Error(
        "render", "camera" + std::to_string(i) + " image",
        "expected a " + std::to_string(cam.width) + "x" + std::to_string(cam.height) + " view");
}

// `region` must lie inside camera i's image.
void check_region(const core::PinholeCamera& cam, std::size_t i, const PixelRect& region) {
  if (region.empty()) return;
  if (region.x0 < 0 || region.y0 < 0 || region.x1 > cam.width || region.y1 > cam.height)
    throw core::Error("render", "camera" + std::to_string(i) + " region",
                      "expected a rectangle inside the " + std::to_string(cam.width) + "x" +
                          std::to_string(cam.height) + " image");
}

double seconds_since(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

}  // namespace

// One camera's slot in the shared framebuffer.
struct CameraSlot {
  core::PinholeCamera canvas;  // the camera as rendered: K shifted by the padding, larger size
  int x0 = 0;                  // left column of the slot in the framebuffer
  int pad_x = 0, pad_y = 0;    // margin rendered around the image when distorting
  bool distort = false;
  std::array<float, 16> clip{};
  cv::Mat map1, map2;                 // the remap (fixed point) when distorting
  core::Plane<std::uint8_t> scratch;  // the undistorted canvas when distorting
};

struct Renderer::Impl {
  std::unique_ptr<GlContext> ctx;
  detail::GlApi gl;
  Sensor sensor;
  std::array<CameraSlot, 2> slots;
  int fb_width = 0, fb_height = 0;
  int samples = 0;

  struct Program {
    GLuint id = 0;
    GLint u_clip = -1, u_model = -1, u_flat = -1, u_tex = -1, u_tex_amount = -1, u_uv_scale = -1,
          u_light = -1, u_ambient = -1, u_diffuse = -1;

    // The locations of the uniforms in program `id` (-1: the program has none of that name).
    void locate_uniforms(const detail::GlApi& gl) {
      const auto loc = [&](const char* n) { return gl.GetUniformLocation(id, n); };
      u_clip = loc("u_clip");
      u_model = loc("u_model");
      u_flat = loc("u_flat");
      u_tex = loc("u_tex");
      u_tex_amount = loc("u_tex_amount");
      u_uv_scale = loc("u_uv_scale");
      u_light = loc("u_light_W");
      u_ambient = loc("u_ambient");
      u_diffuse = loc("u_diffuse");
    }
  };
  enum Shading { kTextured = 0, kPlain = 1, kUnlit = 2, kShadow = 3, kUnlitTextured = 4 };
  std::array<Program, 5> programs;
  GLuint vao = 0;
  GLuint fbo_ms = 0, rb_color_ms = 0, rb_depth_ms = 0;  // the drawing target (MSAA or not)
  GLuint fbo_bg = 0, rb_color_bg = 0, rb_depth_bg = 0;  // the static background, drawn once
  GLuint fbo_resolve = 0, rb_color_resolve = 0;         // single-sample, for read-back
  // What the background holds: valid for these layers (floor, table, track, flat).
  bool bg_valid = false;
  SceneLayers bg_layers;
  GLuint tex_table = 0, tex_train = 0;

  struct Range {
    GLint first = 0;
    GLsizei count = 0;
  };
  GLuint vbo_static = 0;  // floor, table, ties, rails (W)
  Range floor, table, ties, rails;
  GLuint vbo_train = 0;  // the locomotive and its shadow stand-in (Train frame)
  Range train, train_shadow;
  GLuint vbo_arm = 0;  // arm, gripper, coarse arm for the shadow (W), rebuilt when it moves
  Range arm, gripper, arm_shadow;
  // The moving meshes as parts (the arm: pedestal and links 1..6) with their bounding boxes in
  // the mesh frame: a draw restricted to a region skips the parts whose projection cannot
  // reach it (DrawPass::draw_parts), which llvmpipe would otherwise transform and set up only
  // to scissor away.
  struct Part {
    Range range;
    core::Vec3 lo = core::Vec3::Zero(), hi = core::Vec3::Zero();
  };
  struct Parts {
    std::array<Part, 7> part{};
    int n = 0;
    Range all;  // every part: one draw call when nothing can be skipped
  };
  Parts train_parts, train_shadow_parts, arm_parts, gripper_parts, arm_shadow_parts;
  world::ArmState arm_cached;
  bool arm_valid = false;
  MeshBuilder arm_mesh;
  GLuint vbo_markers = 0;
  Range markers;
  GLuint vbo_board = 0;  // the chessboard in its frame B, rebuilt when the pattern changes
  GLuint tex_board = 0;  // its pattern (bilinear, no mipmaps: chessboard_texels)
  Range board_front, board_back;
  std::optional<Chessboard> board_spec;  // what vbo_board holds (its X_WB: the current pose)

  core::Mat4 shadow_matrix = core::Mat4::Identity();

  explicit Impl(const SensorParams& sp) : sensor(sp) {}

  // The constructor's steps, in its order; the context current, under gl_mutex().
  // Slots side by side from x = 0 (distortion maps and margins made); sets fb_width/height.
  void lay_out_slots(const core::StereoRig& rig, const RenderParams& params);
  // The five programs (Shading), the light's uniforms set. Throws on a compile/link error.
  void build_programs(const world::LightParams& light);
  // fbo_ms, fbo_bg (and fbo_resolve when multisampling); sets samples. Throws when incomplete.
  void create_framebuffers(const RenderParams& params);
  // The table and train textures, the VAO and the five vertex buffers (empty).
  void create_textures_and_buffers(const world::WorldParams& world);
  // Floor, table, ties and rails into vbo_static, the train and its stand-in into vbo_train.
  void upload_static_meshes(const world::WorldParams& world);

  // draw_and_read's steps, in its order; the context current, under gl_mutex().
  // The arm, gripper and coarse arm for `arm_state` into vbo_arm (arm_cached := arm_state).
  void rebuild_arm_mesh(const world::ArmState& arm_state);
  // The state every pass starts from: VAO, back-face culling, no blend, all writes on.
  void set_frame_state() const;
  // Whether fbo_bg holds anything other than the static layers of `L`.
  bool background_stale(const SceneLayers& L) const;
  // fbo_bg's colour, depth and stencil into fbo_ms over the regions (framebuffer coordinates,
  // region_in_fb); fbo_ms bound with depth, stencil, scissor.
  void restore_background(const std::array<PixelRect, 2>& fb_regions) const;
  // Resolve, then each wanted slot's region into its view (remapped when distorting).
  void read_back(const std::array<PixelRect, 2>& regions,
                 const std::array<core::ImageView<std::uint8_t>, 2>& outs);
  // Camera i's image region as drawn: the whole canvas when distorting (PixelRect of the slot).
  PixelRect drawn_region(std::size_t i, const PixelRect& region) const {
    const CameraSlot& s = slots[i];
    if (region.empty()) return {};
    return s.distort ? PixelRect::whole(s.canvas.width, s.canvas.height) : region;
  }

  struct DrawPass;
  void create_drawing_fbo(GlBackend backend, GLuint& fbo, GLuint& color, GLuint& depth);
  void create_resolve_fbo(GlBackend backend);

  // Parts of `m` split at the vertex counts ends[0..n) (the last one its size): the ranges
  // and their bounding boxes.
  static Parts parts_of(const MeshBuilder& m, std::size_t first, const std::size_t* ends, int n);

  // Appends what `build` adds to `m` and records those vertices as `range`.
  template <class Build>
  static void mark(MeshBuilder& m, Range& range, Build&& build) {
    range.first = static_cast<GLint>(m.size());
    build();
    range.count = static_cast<GLsizei>(m.size()) - range.first;
  }
};

namespace {

GLuint compile(const detail::GlApi& gl, GLenum type, const char* src) {
  const GLuint s = gl.CreateShader(type);
  gl.ShaderSource(s, 1, &src, nullptr);
  gl.CompileShader(s);
  GLint ok = 0;
  gl.GetShaderiv(s, GL_COMPILE_STATUS, &ok);
  if (ok != GL_TRUE) {
    char log[2048] = {0};
    gl.GetShaderInfoLog(s, sizeof log, nullptr, log);
    throw core::Error("--gl", "shader", std::string("does not compile: ") + log);
  }
  return s;
}

// Program `shading` (SHADING in kFragmentShader) linked with the vertex shader `vs`, attributes
// 0..3 = a_pos, a_normal, a_uv, a_albedo; its fragment shader deleted. Throws
// core::Error("--gl", "shader", ...) when that does not compile, or (vs deleted) does not link.
GLuint link_program(const detail::GlApi& gl, GLuint vs, int shading) {
  const std::string fs_src =
      "#version 130\n#define SHADING " + std::to_string(shading) + "\n" + kFragmentShader;
  const GLuint fs = compile(gl, GL_FRAGMENT_SHADER, fs_src.c_str());
  const GLuint id = gl.CreateProgram();
  gl.AttachShader(id, vs);
  gl.AttachShader(id, fs);
  gl.BindAttribLocation(id, 0, "a_pos");
  gl.BindAttribLocation(id, 1, "a_normal");
  gl.BindAttribLocation(id, 2, "a_uv");
  gl.BindAttribLocation(id, 3, "a_albedo");
  gl.LinkProgram(id);
  GLint linked = 0;
  gl.GetProgramiv(id, GL_LINK_STATUS, &linked);
  gl.DetachShader(id, vs);
  gl.DetachShader(id, fs);
  gl.DeleteShader(fs);
  if (linked != GL_TRUE) {
    char log[2048] = {0};
    gl.GetProgramInfoLog(id, sizeof log, nullptr, log);
    gl.DeleteShader(vs);
    throw core::Error("--gl", "shader", std::string("does not link: ") + log);
  }
  return id;
}

// The mip levels the driver generated for each texture (level 0 first), kept for the process:
// a context's first glGenerateMipmap costs ~50 ms on llvmpipe (it builds the blit it uses), and
// every renderer of a sweep's runs uploads the same two textures. Uploading the driver's own
// levels samples exactly as generating them again would.
class MipLevels {
 public:
  using Levels = std::vector<std::vector<std::uint8_t>>;
  /// The levels of `t` if they were stored (level 0 equal to t's texels), else nullptr.
  std::shared_ptr<const Levels> find(const detail::GreyTexture& t) {
    const std::lock_guard<std::mutex> lock(mutex_);
    for (const auto& e : entries_)
      if (e->front() == t.texels) return e;
    return nullptr;
  }
  void store(Levels levels) {
    const std::lock_guard<std::mutex> lock(mutex_);
    if (entries_.size() < kMaxEntries)
      entries_.push_back(std::make_shared<const Levels>(std::move(levels)));
  }

 private:
  static constexpr std::size_t kMaxEntries = 16;  // a few worlds' textures
  std::mutex mutex_;
  std::vector<std::shared_ptr<const Levels>> entries_;
};

MipLevels& mip_levels() {
  static MipLevels cache;
  return cache;
}

void generate_mip_levels(const detail::GlApi& gl, const detail::GreyTexture& t) {
  // Level 0, the driver's mipmap, and its levels read back for the next renderer.
  gl.TexImage2D(GL_TEXTURE_2D, 0, GL_R8, t.size, t.size, 0, GL_RED, GL_UNSIGNED_BYTE,
                t.texels.data());
  gl.GenerateMipmap(GL_TEXTURE_2D);
  MipLevels::Levels levels{t.texels};
  gl.PixelStorei(GL_PACK_ALIGNMENT, 1);
  for (int level = 1, n = t.size / 2; n >= 1; ++level, n /= 2) {
    levels.emplace_back(static_cast<std::size_t>(n) * static_cast<std::size_t>(n));
    gl.GetTexImage(GL_TEXTURE_2D, level, GL_RED, GL_UNSIGNED_BYTE, levels.back().data());
  }
  mip_levels().store(std::move(levels));
}

GLuint upload_texture(const detail::GlApi& gl, const detail::GreyTexture& t) {
  GLuint id = 0;
  gl.GenTextures(1, &id);
  gl.BindTexture(GL_TEXTURE_2D, id);
  gl.PixelStorei(GL_UNPACK_ALIGNMENT, 1);
  if (const auto levels = mip_levels().find(t)) {
    for (std::size_t level = 0, n = static_cast<std::size_t>(t.size); level < levels->size();
         ++level, n /= 2)
      gl.TexImage2D(GL_TEXTURE_2D, static_cast<GLint>(level), GL_R8, static_cast<GLsizei>(n),
                    static_cast<GLsizei>(n), 0, GL_RED, GL_UNSIGNED_BYTE, (*levels)[level].data());
  } else {
    generate_mip_levels(gl, t);
  }
  gl.TexParameteri(GL_TEXTURE_2D, GL_TEXTURE_WRAP_S, GL_REPEAT);
  gl.TexParameteri(GL_TEXTURE_2D, GL_TEXTURE_WRAP_T, GL_REPEAT);
  gl.TexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MIN_FILTER, GL_LINEAR_MIPMAP_LINEAR);
  gl.TexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MAG_FILTER, GL_LINEAR);
  return id;
}

void upload(const detail::GlApi& gl, GLuint vbo, const std::vector<Vertex>& v, GLenum usage) {
  gl.BindBuffer(GL_ARRAY_BUFFER, vbo);
  gl.BufferData(GL_ARRAY_BUFFER, static_cast<GLsizeiptr>(v.size() * sizeof(Vertex)),
                v.empty() ? nullptr : v.data(), usage);
}

// The reach of a distorted camera's samples in its undistorted image (pixels): the image
// itself, [0, width − 1] x [0, height − 1], widened to every source sample_sources keeps.
struct SourceBounds {
  double lo_x, hi_x, lo_y, hi_y;
};

// For every pixel (u, v) of `cam`'s distorted image, where it lies in the undistorted one:
// mx, my (CV_32FC1, cam's size) := the source, or −1e6 (the constant border, black) where it
// has none or one more than 4 image sizes away.
SourceBounds sample_sources(const core::PinholeCamera& cam, cv::Mat& mx, cv::Mat& my) {
  SourceBounds b{0, static_cast<double>(cam.width - 1), 0, static_cast<double>(cam.height - 1)};
  for (int v = 0; v < cam.height; ++v) {
    for (int u = 0; u < cam.width; ++u) {
      const auto src = cam.undistort_pixel(core::Vec2(u, v));
      float sx = -1e6f, sy = -1e6f;  // no source: the constant border (black)
      if (src && std::abs(src->x()) < 4.0 * cam.width && std::abs(src->y()) < 4.0 * cam.height) {
        sx = static_cast<float>(src->x());
        sy = static_cast<float>(src->y());
        b.lo_x = std::min(b.lo_x, src->x());
        b.hi_x = std::max(b.hi_x, src->x());
        b.lo_y = std::min(b.lo_y, src->y());
        b.hi_y = std::max(b.hi_y, src->y());
      }
      mx.at<float>(v, u) = sx;
      my.at<float>(v, u) = sy;
    }
  }
  return b;
}

// A distorting slot for `cam`: the canvas grown by the margin its samples reach (K shifted by
// it), the remap from the canvas to the distorted image, the scratch canvas.
void set_up_distortion(CameraSlot& s, const core::PinholeCamera& cam) {
  cv::Mat mx(cam.height, cam.width, CV_32FC1), my(cam.height, cam.width, CV_32FC1);
  const SourceBounds b = sample_sources(cam, mx, my);
  // The margin: the samples' reach beyond the image plus one pixel for bilinear taps,
  // at most half the image on each side.
  const auto margin = [](double over, int side) {
    return std::clamp(static_cast<int>(std::ceil(over)) + 2, 0, side / 2);
  };
  const int pad_x =
      std::max(margin(-b.lo_x, cam.width), margin(b.hi_x - (cam.width - 1), cam.width));
  const int pad_y =
      std::max(margin(-b.lo_y, cam.height), margin(b.hi_y - (cam.height - 1), cam.height));
  s.pad_x = pad_x;
  s.pad_y = pad_y;
  s.canvas.width = cam.width + 2 * pad_x;
  s.canvas.height = cam.height + 2 * pad_y;
  s.canvas.cx = cam.cx + pad_x;
  s.canvas.cy = cam.cy + pad_y;
  mx += static_cast<float>(pad_x);
  my += static_cast<float>(pad_y);
  cv::convertMaps(mx, my, s.map1, s.map2, CV_16SC2);
  s.scratch.reset(s.canvas.width, s.canvas.height);
}

// Region `r` of slot `s` of the bound read framebuffer into the same pixels of `out` (camera
// size); when distorting, the whole slot through the scratch canvas and the remap. Leaves
// GL_PACK_ROW_LENGTH set.
void read_slot(const detail::GlApi& gl, CameraSlot& s, const core::ImageView<std::uint8_t>& out,
               const PixelRect& r) {
  if (!s.distort) {
    gl.PixelStorei(GL_PACK_ROW_LENGTH, static_cast<GLint>(out.stride_bytes));
    gl.ReadPixels(s.x0 + r.x0, r.y0, r.x1 - r.x0, r.y1 - r.y0, GL_RED, GL_UNSIGNED_BYTE,
                  out.row(r.y0) + r.x0);
    return;
  }
  gl.PixelStorei(GL_PACK_ROW_LENGTH, static_cast<GLint>(s.scratch.stride_bytes()));
  gl.ReadPixels(s.x0, 0, s.canvas.width, s.canvas.height, GL_RED, GL_UNSIGNED_BYTE,
                s.scratch.row(0));
  const cv::Mat src(s.canvas.height, s.canvas.width, CV_8UC1, s.scratch.row(0),
                    static_cast<std::size_t>(s.scratch.stride_bytes()));
  cv::Mat dst(out.height, out.width, CV_8UC1, out.data, static_cast<std::size_t>(out.stride_bytes));
  cv::remap(src, dst, s.map1, s.map2, cv::INTER_LINEAR, cv::BORDER_CONSTANT, cv::Scalar(0));
}

// The point light's projection onto the table plane π = (0, 0, 1, −h):
// M = (π·l) I − l πᵀ, l = (light, 1); M p lies on π for every p below the light.
core::Mat4 table_shadow_matrix(const world::WorldParams& world) {
  const double h = world.table.centre_W.z();
  const Eigen::Vector4d l = world.light.p_W.homogeneous();
  const Eigen::Vector4d plane(0, 0, 1, -h);
  return plane.dot(l) * core::Mat4::Identity() - l * plane.transpose();
}

// All GL work in the process, one renderer at a time: every Renderer function that makes its
// context current holds this. `trackgrasp sweep --threads 2` in the render mode runs one
// renderer per run on each TBB worker. Serialising only the set-up (contexts created and
// destroyed one at a time: ThreadSanitizer had reported races inside LLVM's lazily built
// statics reached from Mesa's context creation) was not enough: such sweeps still crashed about
// once in 50–250 runs, inside libOSMesa, with both workers drawing (session 7's core dump:
// Renderer::draw_and_read on both threads, the fault in OSMesa's code; docs/reliability.md).
// Each context was only ever used by its own thread, so the fault is in the state Mesa's OSMesa
// contexts share. The lock costs the render mode's two-worker sweeps part of their speed-up
// (docs/reliability.md has the figures); one run on one thread loses nothing.
std::mutex& gl_mutex() {
  static std::mutex m;
  return m;
}

}  // namespace

void Renderer::Impl::lay_out_slots(const core::StereoRig& rig, const RenderParams& params) {
  // With distortion, render a margin wide enough for every source pixel.
  int x0 = 0;
  for (std::size_t i = 0; i < 2; ++i) {
    CameraSlot& s = slots[i];
    const core::PinholeCamera& cam = rig.cameras[i];
    s.canvas = cam;
    s.distort = params.distort && cam.has_distortion();
    if (s.distort) set_up_distortion(s, cam);
    s.x0 = x0;
    x0 += s.canvas.width;
    s.clip = to_gl(clip_from_world(s.canvas, params.near_m, params.far_m));
  }
  fb_width = x0;
  fb_height = std::max(slots[0].canvas.height, slots[1].canvas.height);
}

void Renderer::Impl::build_programs(const world::LightParams& light) {
  const GLuint vs = compile(gl, GL_VERTEX_SHADER, kVertexShader);
  for (int k = 0; k < 5; ++k) {
    Program& pr = programs[static_cast<std::size_t>(k)];
    pr.id = link_program(gl, vs, k);
    pr.locate_uniforms(gl);
    gl.UseProgram(pr.id);
    if (pr.u_tex >= 0) gl.Uniform1i(pr.u_tex, 0);
    if (pr.u_light >= 0)
      gl.Uniform3f(pr.u_light, static_cast<float>(light.p_W.x()), static_cast<float>(light.p_W.y()),
                   static_cast<float>(light.p_W.z()));
    if (pr.u_ambient >= 0) gl.Uniform1f(pr.u_ambient, static_cast<float>(light.ambient));
    if (pr.u_diffuse >= 0) gl.Uniform1f(pr.u_diffuse, static_cast<float>(light.diffuse));
  }
  gl.DeleteShader(vs);
}

void Renderer::Impl::create_framebuffers(const RenderParams& params) {
  // Colour R8 (grey), depth 24 + stencil 8.
  GLint max_samples = 0;
  gl.GetIntegerv(GL_MAX_SAMPLES, &max_samples);
  samples = std::min(params.msaa_samples, static_cast<int>(max_samples));
  if (samples == 1) samples = 0;
  // The drawing target and the static background (same format, so one blit restores it).
  create_drawing_fbo(params.gl, fbo_ms, rb_color_ms, rb_depth_ms);
  create_drawing_fbo(params.gl, fbo_bg, rb_color_bg, rb_depth_bg);
  if (samples > 0) create_resolve_fbo(params.gl);
}

// A framebuffer of fb_width x fb_height, `samples` samples: colour R8 + depth 24/stencil 8.
void Renderer::Impl::create_drawing_fbo(GlBackend backend, GLuint& fbo, GLuint& color,
                                        GLuint& depth) {
  gl.GenFramebuffers(1, &fbo);
  gl.GenRenderbuffers(1, &color);
  gl.GenRenderbuffers(1, &depth);
  gl.BindFramebuffer(GL_FRAMEBUFFER, fbo);
  gl.BindRenderbuffer(GL_RENDERBUFFER, color);
  gl.RenderbufferStorageMultisample(GL_RENDERBUFFER, samples, GL_R8, fb_width, fb_height);
  gl.FramebufferRenderbuffer(GL_FRAMEBUFFER, GL_COLOR_ATTACHMENT0, GL_RENDERBUFFER, color);
  gl.BindRenderbuffer(GL_RENDERBUFFER, depth);
  gl.RenderbufferStorageMultisample(GL_RENDERBUFFER, samples, GL_DEPTH24_STENCIL8, fb_width,
                                    fb_height);
  gl.FramebufferRenderbuffer(GL_FRAMEBUFFER, GL_DEPTH_STENCIL_ATTACHMENT, GL_RENDERBUFFER, depth);
  if (gl.CheckFramebufferStatus(GL_FRAMEBUFFER) != GL_FRAMEBUFFER_COMPLETE)
    throw core::Error("--gl", std::string(gl_backend_name(backend)),
                      "the drawing framebuffer is incomplete (R8 + depth/stencil, " +
                          std::to_string(samples) + " samples)");
}

// fbo_resolve: single-sample colour R8, fb_width x fb_height, the target of the MSAA resolve.
void Renderer::Impl::create_resolve_fbo(GlBackend backend) {
  gl.GenFramebuffers(1, &fbo_resolve);
  gl.GenRenderbuffers(1, &rb_color_resolve);
  gl.BindFramebuffer(GL_FRAMEBUFFER, fbo_resolve);
  gl.BindRenderbuffer(GL_RENDERBUFFER, rb_color_resolve);
  gl.RenderbufferStorage(GL_RENDERBUFFER, GL_R8, fb_width, fb_height);
  gl.FramebufferRenderbuffer(GL_FRAMEBUFFER, GL_COLOR_ATTACHMENT0, GL_RENDERBUFFER,
                             rb_color_resolve);
  if (gl.CheckFramebufferStatus(GL_FRAMEBUFFER) != GL_FRAMEBUFFER_COMPLETE)
    throw core::Error("--gl", std::string(gl_backend_name(backend)),
                      "the resolve framebuffer is incomplete");
}

void Renderer::Impl::create_textures_and_buffers(const world::WorldParams& world) {
  tex_table = upload_texture(gl, detail::table_texture(world.table.texture_seed));
  tex_train = upload_texture(gl, detail::train_texture(world.train.texture_seed));
  gl.GenVertexArrays(1, &vao);
  gl.BindVertexArray(vao);
  GLuint vbos[5];
  gl.GenBuffers(5, vbos);
  vbo_static = vbos[0];
  vbo_train = vbos[1];
  vbo_arm = vbos[2];
  vbo_markers = vbos[3];
  vbo_board = vbos[4];
}

void Renderer::Impl::upload_static_meshes(const world::WorldParams& world) {
  MeshBuilder all, rail_mesh;
  mark(all, floor, [&] { detail::build_floor(all, world); });
  mark(all, table, [&] { detail::build_table(all, world); });
  mark(all, ties, [&] { detail::build_track(all, world, rail_mesh); });
  rails.first = static_cast<GLint>(all.size());
  rails.count = static_cast<GLsizei>(rail_mesh.size());
  all.vertices().insert(all.vertices().end(), rail_mesh.vertices().begin(),
                        rail_mesh.vertices().end());
  upload(gl, vbo_static, all.vertices(), GL_STATIC_DRAW);
  MeshBuilder train_mesh;
  detail::build_train(train_mesh, world.train);
  train = {0, static_cast<GLsizei>(train_mesh.size())};
  detail::build_train_shadow_proxy(train_mesh, world.train);
  train_shadow = {train.count, static_cast<GLsizei>(train_mesh.size()) - train.count};
  upload(gl, vbo_train, train_mesh.vertices(), GL_STATIC_DRAW);
  const std::size_t train_end = static_cast<std::size_t>(train.count), all_end = train_mesh.size();
  train_parts = parts_of(train_mesh, 0, &train_end, 1);
  train_shadow_parts = parts_of(train_mesh, train_end, &all_end, 1);
}

Renderer::Impl::Parts Renderer::Impl::parts_of(const MeshBuilder& m, std::size_t first,
                                               const std::size_t* ends, int n) {
  Parts ps;
  ps.n = n;
  std::size_t begin = first;
  const std::vector<Vertex>& v = m.vertices();
  for (int i = 0; i < n; ++i) {
    Part& p = ps.part[static_cast<std::size_t>(i)];
    const std::size_t end = ends[i];
    p.range = {static_cast<GLint>(begin), static_cast<GLsizei>(end - begin)};
    p.lo = core::Vec3::Constant(std::numeric_limits<double>::infinity());
    p.hi = -p.lo;
    for (std::size_t k = begin; k < end; ++k) {
      const core::Vec3 q(v[k].p[0], v[k].p[1], v[k].p[2]);
      p.lo = p.lo.cwiseMin(q);
      p.hi = p.hi.cwiseMax(q);
    }
    begin = end;
  }
  ps.all = {static_cast<GLint>(first), static_cast<GLsizei>(begin - first)};
  return ps;
}

void Renderer::Impl::rebuild_arm_mesh(const world::ArmState& arm_state) {
  MeshBuilder& m = arm_mesh;
  m.vertices().clear();
  std::array<std::size_t, 7> ends{};
  mark(m, arm, [&] { detail::build_arm(m, arm_state, 8, &ends); });
  arm_parts = parts_of(m, 0, ends.data(), 7);
  mark(m, gripper, [&] { detail::build_gripper(m, arm_state); });
  const std::size_t gripper_end = m.size();
  gripper_parts = parts_of(m, static_cast<std::size_t>(gripper.first), &gripper_end, 1);
  mark(m, arm_shadow, [&] { detail::build_arm(m, arm_state, 4, &ends); });
  arm_shadow_parts = parts_of(m, static_cast<std::size_t>(arm_shadow.first), ends.data(), 7);
  upload(gl, vbo_arm, arm_mesh.vertices(), GL_DYNAMIC_DRAW);
  arm_cached = arm_state;
  arm_valid = true;
}

void Renderer::Impl::set_frame_state() const {
  gl.BindVertexArray(vao);
  // Back faces are culled (half the triangles of a closed solid never reach llvmpipe's
  // rasteriser). The meshes wind counter-clockwise seen from outside; the projection's y flip
  // (projection.hpp) makes that clockwise in window coordinates.
  gl.Enable(GL_CULL_FACE);
  gl.CullFace(GL_BACK);
  gl.FrontFace(GL_CW);
  gl.Disable(GL_BLEND);
  gl.ColorMask(GL_TRUE, GL_TRUE, GL_TRUE, GL_TRUE);
  gl.DepthMask(GL_TRUE);
  gl.StencilMask(0xFF);
  gl.DepthFunc(GL_LESS);
  gl.ActiveTexture(GL_TEXTURE0);
}

// The static background — floor, table, track, the same in every frame because the cameras
// are fixed — is drawn once into its own framebuffer (colour, depth and the receivers'
// stencil) and restored by one blit per frame; llvmpipe pays for its big textured triangles
// once instead of every cycle.
bool Renderer::Impl::background_stale(const SceneLayers& L) const {
  return !bg_valid || bg_layers.floor != L.floor || bg_layers.table != L.table ||
         bg_layers.track != L.track || bg_layers.flat != L.flat;
}

void Renderer::Impl::restore_background(const std::array<PixelRect, 2>& regions) const {
  gl.Disable(GL_SCISSOR_TEST);
  gl.BindFramebuffer(GL_READ_FRAMEBUFFER, fbo_bg);
  gl.BindFramebuffer(GL_DRAW_FRAMEBUFFER, fbo_ms);
  // Only what will be drawn and read: a blit per slot region (a copy, so a region of it is the
  // whole blit's pixels there).
  for (std::size_t i = 0; i < 2; ++i) {
    const PixelRect r = drawn_region(i, regions[i]);
    if (r.empty()) continue;
    const int x0 = slots[i].x0 + r.x0, x1 = slots[i].x0 + r.x1;
    gl.BlitFramebuffer(x0, r.y0, x1, r.y1, x0, r.y0, x1, r.y1,
                       GL_COLOR_BUFFER_BIT | GL_DEPTH_BUFFER_BIT | GL_STENCIL_BUFFER_BIT,
                       GL_NEAREST);
  }
  gl.BindFramebuffer(GL_FRAMEBUFFER, fbo_ms);
  gl.Enable(GL_DEPTH_TEST);
  gl.Enable(GL_STENCIL_TEST);
  gl.Enable(GL_SCISSOR_TEST);
}

void Renderer::Impl::read_back(const std::array<PixelRect, 2>& regions,
                               const std::array<core::ImageView<std::uint8_t>, 2>& outs) {
  GLuint read_fbo = fbo_ms;
  if (samples > 0) {
    gl.BindFramebuffer(GL_READ_FRAMEBUFFER, fbo_ms);
    gl.BindFramebuffer(GL_DRAW_FRAMEBUFFER, fbo_resolve);
    for (std::size_t i = 0; i < 2; ++i) {  // the resolve is per pixel: a region of it suffices
      const PixelRect r = drawn_region(i, regions[i]);
      if (r.empty()) continue;
      const int x0 = slots[i].x0 + r.x0, x1 = slots[i].x0 + r.x1;
      gl.BlitFramebuffer(x0, r.y0, x1, r.y1, x0, r.y0, x1, r.y1, GL_COLOR_BUFFER_BIT, GL_NEAREST);
    }
    read_fbo = fbo_resolve;
  }
  gl.BindFramebuffer(GL_READ_FRAMEBUFFER, read_fbo);
  gl.PixelStorei(GL_PACK_ALIGNMENT, 1);
  for (std::size_t i = 0; i < 2; ++i)
    if (!regions[i].empty()) read_slot(gl, slots[i], outs[i], drawn_region(i, regions[i]));
  gl.PixelStorei(GL_PACK_ROW_LENGTH, 0);
}

// The draw calls of one frame into the bound framebuffer: the shared vertex layout, the
// program choice per layer and material, and the camera slot being drawn.
struct Renderer::Impl::DrawPass {
  Impl& r;
  const detail::GlApi& gl;
  const SceneLayers& L;
  const CameraSlot* camera = nullptr;  // whose u_clip the programs need (set_camera)
  PixelRect region;                    // the scissor, in the slot's pixels
  bool whole = true;                   // the scissor is the whole slot: nothing is skipped
  const core::Mat4 I = core::Mat4::Identity();

  DrawPass(Impl& impl, const SceneLayers& layers) : r(impl), gl(impl.gl), L(layers) {}

  // Viewport and scissor on slot `s`; later programs take its clip matrix.
  void set_camera(const CameraSlot& s) {
    set_camera(s, PixelRect::whole(s.canvas.width, s.canvas.height));
  }
  // The same with the scissor on region `r` of the slot only: the viewport (so every
  // vertex's window position) stays the whole slot's, the scissor drops fragments outside r.
  void set_camera(const CameraSlot& s, const PixelRect& r) {
    gl.Viewport(s.x0, 0, s.canvas.width, s.canvas.height);
    gl.Scissor(s.x0 + r.x0, r.y0, r.x1 - r.x0, r.y1 - r.y0);
    camera = &s;
    region = r;
    whole = s.distort || r == PixelRect::whole(s.canvas.width, s.canvas.height);
  }
  // Whether part p placed by `model` (projective for the shadows) may cover a pixel of the
  // region: false only when all eight corners of its box lie in front of the camera and their
  // projections' bounding box, grown by a pixel, misses the region.
  bool may_reach(const Part& p, const core::Mat4& model) const;
  // The parts of `ps` that may reach the region, as in draw (runs of them merged into one call).
  void draw_parts(const Parts& ps, const core::Mat4& model, GLuint texture, double period_m,
                  double tex_amount) const;
  // The program and uniforms of draw() for `model`.
  void prepare(const core::Mat4& model, GLuint texture, double period_m, double tex_amount) const;
  // DrawArrays over the parts of `ps` that may reach the region (`model` places them).
  void draw_reaching(const Parts& ps, const core::Mat4& model) const;
  void bind_vbo(GLuint vbo) const;
  const Program& use(Shading k) const;
  void draw(const Range& range, const core::Mat4& model, GLuint texture, double period_m,
            double tex_amount) const;
  void draw_background();
  void draw_moving(const core::Mat4& X_WTrain) const;
  void draw_markers() const;
  void draw_chessboard() const;
  void draw_shadows(const core::Mat4& X_WTrain) const;
};

// `vbo` as the source of attributes 0..3 (Vertex: position, normal, uv, albedo).
void Renderer::Impl::DrawPass::bind_vbo(GLuint vbo) const {
  gl.BindBuffer(GL_ARRAY_BUFFER, vbo);
  const auto stride = static_cast<GLsizei>(sizeof(Vertex));
  gl.EnableVertexAttribArray(0);
  gl.EnableVertexAttribArray(1);
  gl.EnableVertexAttribArray(2);
  gl.EnableVertexAttribArray(3);
  gl.VertexAttribPointer(0, 3, GL_FLOAT, GL_FALSE, stride, reinterpret_cast<const void*>(0));
  gl.VertexAttribPointer(1, 3, GL_FLOAT, GL_FALSE, stride,
                         reinterpret_cast<const void*>(3 * sizeof(float)));
  gl.VertexAttribPointer(2, 2, GL_FLOAT, GL_FALSE, stride,
                         reinterpret_cast<const void*>(6 * sizeof(float)));
  gl.VertexAttribPointer(3, 1, GL_FLOAT, GL_FALSE, stride,
                         reinterpret_cast<const void*>(8 * sizeof(float)));
}

// Program `k` in use, with the current camera's clip matrix.
const Renderer::Impl::Program& Renderer::Impl::DrawPass::use(Shading k) const {
  const Program& pr = r.programs[static_cast<std::size_t>(k)];
  gl.UseProgram(pr.id);
  gl.UniformMatrix4fv(pr.u_clip, 1, GL_FALSE, camera->clip.data());
  return pr;
}

// `range` of the bound buffer placed by `model`: lit (texture 0: untextured, else the GL id
// with its period in metres and its amount in [0, 1]), or white when L.flat.
void Renderer::Impl::DrawPass::draw(const Range& range, const core::Mat4& model, GLuint texture,
                                    double period_m, double tex_amount) const {
  if (range.count <= 0) return;
  prepare(model, texture, period_m, tex_amount);
  gl.DrawArrays(GL_TRIANGLES, range.first, range.count);
}

bool Renderer::Impl::DrawPass::may_reach(const Part& p, const core::Mat4& model) const {
  if (whole) return true;
  const core::PinholeCamera& cam = camera->canvas;
  const core::Mat3 R_CW = cam.X_WC.linear().transpose();
  const core::Vec3 p_CW = -(R_CW * cam.X_WC.translation());
  double u0 = std::numeric_limits<double>::infinity(), u1 = -u0, v0 = u0, v1 = -u0;
  for (int k = 0; k < 8; ++k) {
    const core::Vec3 corner((k & 1) ? p.hi.x() : p.lo.x(), (k & 2) ? p.hi.y() : p.lo.y(),
                            (k & 4) ? p.hi.z() : p.lo.z());
    const Eigen::Vector4d q = model * corner.homogeneous();
    if (!(q.w() > 1e-9)) return true;  // at or beyond infinity (the shadow's map)
    const core::Vec3 c = R_CW * (q.head<3>() / q.w()) + p_CW;
    if (!(c.z() > 1e-3)) return true;  // at or behind the camera: GL clips, do not guess
    const double u = cam.fx * c.x() / c.z() + cam.cx, v = cam.fy * c.y() / c.z() + cam.cy;
    u0 = std::min(u0, u);
    u1 = std::max(u1, u);
    v0 = std::min(v0, v);
    v1 = std::max(v1, v);
  }
  // A pixel (x, y) is covered only if its centre (x, y) lies in a projected triangle, so in
  // [u0, u1] x [v0, v1]; one pixel more for the rasteriser's fixed point.
  return u1 + 1.0 >= region.x0 && u0 - 1.0 <= region.x1 - 1 && v1 + 1.0 >= region.y0 &&
         v0 - 1.0 <= region.y1 - 1;
}

void Renderer::Impl::DrawPass::draw_reaching(const Parts& ps, const core::Mat4& model) const {
  if (whole) {
    if (ps.all.count > 0) gl.DrawArrays(GL_TRIANGLES, ps.all.first, ps.all.count);
    return;
  }
  GLint first = 0;
  GLsizei count = 0;  // the run of reaching parts being merged
  for (int i = 0; i < ps.n; ++i) {
    const Part& p = ps.part[static_cast<std::size_t>(i)];
    if (p.range.count > 0 && may_reach(p, model)) {
      if (count == 0) first = p.range.first;
      count += p.range.count;
      continue;
    }
    if (count > 0) gl.DrawArrays(GL_TRIANGLES, first, count);
    count = 0;
  }
  if (count > 0) gl.DrawArrays(GL_TRIANGLES, first, count);
}

void Renderer::Impl::DrawPass::draw_parts(const Parts& ps, const core::Mat4& model, GLuint texture,
                                          double period_m, double tex_amount) const {
  if (ps.all.count <= 0) return;
  bool any = whole;
  for (int i = 0; i < ps.n && !any; ++i)
    any = may_reach(ps.part[static_cast<std::size_t>(i)], model);
  if (!any) return;
  prepare(model, texture, period_m, tex_amount);
  draw_reaching(ps, model);
}

void Renderer::Impl::DrawPass::prepare(const core::Mat4& model, GLuint texture, double period_m,
                                       double tex_amount) const {
  const auto m = to_gl(model);
  if (L.flat) {
    const Program& pr = use(kUnlit);
    gl.Uniform1f(pr.u_flat, 1.0f);
    gl.UniformMatrix4fv(pr.u_model, 1, GL_FALSE, m.data());
  } else if (texture != 0) {
    const Program& pr = use(kTextured);
    gl.BindTexture(GL_TEXTURE_2D, texture);
    gl.Uniform1f(pr.u_tex_amount, static_cast<float>(tex_amount));
    gl.Uniform1f(pr.u_uv_scale, static_cast<float>(1.0 / period_m));
    gl.UniformMatrix4fv(pr.u_model, 1, GL_FALSE, m.data());
  } else {
    const Program& pr = use(kPlain);
    gl.UniformMatrix4fv(pr.u_model, 1, GL_FALSE, m.data());
  }
}

// Step 0 (the file's comment): the static layers of L into fbo_bg for both slots; the
// background is then valid for L.
void Renderer::Impl::DrawPass::draw_background() {
  gl.BindFramebuffer(GL_FRAMEBUFFER, r.fbo_bg);
  gl.Disable(GL_SCISSOR_TEST);
  gl.ClearColor(0, 0, 0, 0);
  gl.ClearDepth(1.0);
  gl.ClearStencil(0);
  gl.Clear(GL_COLOR_BUFFER_BIT | GL_DEPTH_BUFFER_BIT | GL_STENCIL_BUFFER_BIT);
  gl.Enable(GL_DEPTH_TEST);
  gl.Enable(GL_STENCIL_TEST);
  gl.Enable(GL_SCISSOR_TEST);
  gl.StencilOp(GL_KEEP, GL_KEEP, GL_REPLACE);
  bind_vbo(r.vbo_static);
  for (const CameraSlot& s : r.slots) {
    set_camera(s);
    // Receivers of shadows: stencil := 1; the floor: stencil := 0.
    gl.StencilFunc(GL_ALWAYS, 1, 0xFF);
    if (L.table) draw(r.table, I, r.tex_table, kTableTexturePeriodM, 1.0);
    if (L.track) {
      draw(r.ties, I, r.tex_table, 0.5 * kTableTexturePeriodM, 1.0);
      draw(r.rails, I, 0, 1.0, 0.0);
    }
    gl.StencilFunc(GL_ALWAYS, 0, 0xFF);
    if (L.floor) draw(r.floor, I, r.tex_table, 3.0 * kTableTexturePeriodM, 0.8);
  }
  r.bg_valid = true;
  r.bg_layers = L;
}

// Step 2 for the current camera: train (placed by X_WTrain), arm, gripper, markers, chessboard.
void Renderer::Impl::DrawPass::draw_moving(const core::Mat4& X_WTrain) const {
  // The moving things hide the receivers they cover: stencil := 0.
  gl.StencilFunc(GL_ALWAYS, 0, 0xFF);
  gl.StencilOp(GL_KEEP, GL_KEEP, GL_REPLACE);
  if (L.train) {
    bind_vbo(r.vbo_train);
    draw_parts(r.train_parts, X_WTrain, r.tex_train, kTrainTexturePeriodM, 0.6);
  }
  if (L.arm || L.gripper) {
    bind_vbo(r.vbo_arm);
    if (L.arm) draw_parts(r.arm_parts, I, 0, 1.0, 0.0);
    if (L.gripper) draw_parts(r.gripper_parts, I, 0, 1.0, 0.0);
  }
  if (r.markers.count > 0) draw_markers();
  if (L.chessboard && r.board_spec) draw_chessboard();
}

void Renderer::Impl::DrawPass::draw_markers() const {
  bind_vbo(r.vbo_markers);
  const Program& pr = use(kUnlit);
  gl.UniformMatrix4fv(pr.u_model, 1, GL_FALSE, to_gl(I).data());
  gl.Uniform1f(pr.u_flat, -1.0f);  // each marker's own grey
  gl.DrawArrays(GL_TRIANGLES, r.markers.first, r.markers.count);
}

// Unlit: its greys as given, flat or not. The front is one textured quad (bilinear texels a
// fraction of a square wide: the edges are ramps centred on the true square boundaries,
// perspective-correct), the back one mid-grey quad.
void Renderer::Impl::DrawPass::draw_chessboard() const {
  bind_vbo(r.vbo_board);
  const auto model = to_gl(r.board_spec->X_WB.matrix());
  const Program& pt = use(kUnlitTextured);
  gl.BindTexture(GL_TEXTURE_2D, r.tex_board);
  gl.UniformMatrix4fv(pt.u_model, 1, GL_FALSE, model.data());
  gl.DrawArrays(GL_TRIANGLES, r.board_front.first, r.board_front.count);
  const Program& pb = use(kUnlit);
  gl.UniformMatrix4fv(pb.u_model, 1, GL_FALSE, model.data());
  gl.Uniform1f(pb.u_flat, -1.0f);
  gl.DrawArrays(GL_TRIANGLES, r.board_back.first, r.board_back.count);
}

// Step 3 for the current camera: the train's and the arm's shadows on the receivers, once per
// pixel; the state of step 2 restored after.
void Renderer::Impl::DrawPass::draw_shadows(const core::Mat4& X_WTrain) const {
  gl.Disable(GL_CULL_FACE);  // flattened, the triangles' winding means nothing
  gl.Disable(GL_DEPTH_TEST);
  gl.DepthMask(GL_FALSE);
  gl.Enable(GL_BLEND);
  gl.BlendFunc(GL_DST_COLOR, GL_ZERO);  // dst := dst · src
  gl.StencilFunc(GL_EQUAL, 1, 0xFF);
  gl.StencilOp(GL_KEEP, GL_KEEP, GL_INCR);
  const Program& pr = use(kShadow);
  const auto shadow = [&](const Parts& ps, const core::Mat4& model) {
    if (ps.all.count <= 0) return;
    const core::Mat4 flat = r.shadow_matrix * model;
    gl.UniformMatrix4fv(pr.u_model, 1, GL_FALSE, to_gl(flat).data());
    draw_reaching(ps, flat);
  };
  if (L.train) {
    bind_vbo(r.vbo_train);
    shadow(r.train_shadow_parts, X_WTrain);
  }
  if (L.arm || L.gripper) {
    bind_vbo(r.vbo_arm);
    if (L.arm) shadow(r.arm_shadow_parts, I);
    if (L.gripper) shadow(r.gripper_parts, I);
  }
  gl.Disable(GL_BLEND);
  gl.DepthMask(GL_TRUE);
  gl.Enable(GL_DEPTH_TEST);
  gl.Enable(GL_CULL_FACE);
}

Renderer::Renderer(const world::WorldParams& world, const core::StereoRig& rig,
                   const RenderParams& params)
    : world_(world), rig_(rig), params_(params) {
  const std::lock_guard<std::mutex> lock(gl_mutex());
  check_params(rig, params);
  impl_ = std::make_unique<Impl>(params.sensor);
  Impl& r = *impl_;
  r.ctx = GlContext::create(params.gl);
  r.gl.load(*r.ctx);
  r.lay_out_slots(rig, params);
  r.build_programs(world.light);
  r.create_framebuffers(params);
  r.create_textures_and_buffers(world);
  r.upload_static_meshes(world);
  r.shadow_matrix = table_shadow_matrix(world);
  if (r.gl.GetError() != GL_NO_ERROR)
    throw core::Error("--gl", std::string(gl_backend_name(params.gl)), "GL set-up failed");
}

Renderer::~Renderer() {
  const std::lock_guard<std::mutex> lock(gl_mutex());
  release_gl();
  impl_.reset();  // the context itself, under the lock too
}

void Renderer::release_gl() {
  if (!impl_ || !impl_->ctx) return;
  Impl& r = *impl_;
  r.ctx->make_current();
  const detail::GlApi& gl = r.gl;
  if (gl.DeleteRenderbuffers == nullptr) return;  // the loader failed part-way
  for (const Impl::Program& pr : r.programs) gl.DeleteProgram(pr.id);
  const GLuint vbos[5] = {r.vbo_static, r.vbo_train, r.vbo_arm, r.vbo_markers, r.vbo_board};
  gl.DeleteBuffers(5, vbos);
  gl.DeleteVertexArrays(1, &r.vao);
  const GLuint tex[3] = {r.tex_table, r.tex_train, r.tex_board};
  gl.DeleteTextures(r.tex_board != 0 ? 3 : 2, tex);
  const GLuint fbos[3] = {r.fbo_ms, r.fbo_bg, r.fbo_resolve};
  gl.DeleteFramebuffers(3, fbos);
  const GLuint rbs[5] = {r.rb_color_ms, r.rb_depth_ms, r.rb_color_bg, r.rb_depth_bg,
                         r.rb_color_resolve};
  gl.DeleteRenderbuffers(5, rbs);
}

const GlInfo& Renderer::gl_info() const { return impl_->ctx->info(); }

bool Renderer::shadow_point(const core::Vec3& p_W, core::Vec3& on_table_W) const {
  const Eigen::Vector4d q = impl_->shadow_matrix * p_W.homogeneous();
  if (!(q.w() > 1e-12)) return false;
  on_table_W = q.head<3>() / q.w();
  return true;
}

void Renderer::set_markers(std::span<const Marker> markers) {
  const std::lock_guard<std::mutex> lock(gl_mutex());
  Impl& r = *impl_;
  MeshBuilder m;
  detail::build_markers(m, markers);
  r.ctx->make_current();
  upload(r.gl, r.vbo_markers, m.vertices(), GL_DYNAMIC_DRAW);
  r.markers = {0, static_cast<GLsizei>(m.size())};
}

void Renderer::set_chessboard(const std::optional<Chessboard>& board) {
  const std::lock_guard<std::mutex> lock(gl_mutex());
  Impl& r = *impl_;
  if (!board) {
    r.board_spec.reset();
    return;
  }
  const Chessboard& b = *board;
  if (b.inner_cols < 2 || b.inner_rows < 2)
    throw core::Error("render", "chessboard",
                      "expected at least 2x2 inner corners, got " + std::to_string(b.inner_cols) +
                          "x" + std::to_string(b.inner_rows));
  if (!(std::isfinite(b.square_m) && b.square_m > 0))
    throw core::Error("render", "chessboard", "expected a positive, finite square side");
  if (!b.X_WB.matrix().allFinite())
    throw core::Error("render", "chessboard", "expected a finite board pose X_WB");
  const bool same_pattern =
      r.board_spec && r.board_spec->inner_cols == b.inner_cols &&
      r.board_spec->inner_rows == b.inner_rows && r.board_spec->square_m == b.square_m &&
      r.board_spec->dark_grey == b.dark_grey && r.board_spec->light_grey == b.light_grey;
  if (!same_pattern) {
    MeshBuilder m;
    detail::build_chessboard(m, b);
    int tw = 0, th = 0;
    const std::vector<std::uint8_t> texels = detail::chessboard_texels(b, tw, th);
    r.ctx->make_current();
    const detail::GlApi& gl = r.gl;
    upload(gl, r.vbo_board, m.vertices(), GL_STATIC_DRAW);
    r.board_front = {0, 6};
    r.board_back = {6, static_cast<GLsizei>(m.size()) - 6};
    if (r.tex_board == 0) gl.GenTextures(1, &r.tex_board);
    gl.BindTexture(GL_TEXTURE_2D, r.tex_board);
    gl.PixelStorei(GL_UNPACK_ALIGNMENT, 1);
    gl.TexImage2D(GL_TEXTURE_2D, 0, GL_R8, tw, th, 0, GL_RED, GL_UNSIGNED_BYTE, texels.data());
    gl.TexParameteri(GL_TEXTURE_2D, GL_TEXTURE_WRAP_S, GL_CLAMP_TO_EDGE);
    gl.TexParameteri(GL_TEXTURE_2D, GL_TEXTURE_WRAP_T, GL_CLAMP_TO_EDGE);
    gl.TexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MIN_FILTER, GL_LINEAR);
    gl.TexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MAG_FILTER, GL_LINEAR);
    gl.TexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MAX_LEVEL, 0);
  }
  r.board_spec = b;
}

void Renderer::render_stereo(const world::WorldState& state, std::int64_t frame,
                             core::ImageView<std::uint8_t> out0,
                             core::ImageView<std::uint8_t> out1) {
  render_stereo(state, frame, out0, out1,
                {PixelRect::whole(rig_.cameras[0].width, rig_.cameras[0].height),
                 PixelRect::whole(rig_.cameras[1].width, rig_.cameras[1].height)});
}

void Renderer::render_stereo(const world::WorldState& state, std::int64_t frame,
                             core::ImageView<std::uint8_t> out0, core::ImageView<std::uint8_t> out1,
                             const std::array<PixelRect, 2>& regions) {
  draw_and_read(state, frame, {out0, out1}, regions);
}

void Renderer::render(const world::WorldState& state, int camera, std::int64_t frame,
                      core::ImageView<std::uint8_t> out) {
  if (camera != 0 && camera != 1)
    throw core::Error("render", "camera", "expected 0 or 1, got " + std::to_string(camera));
  const std::size_t c = static_cast<std::size_t>(camera);
  std::array<core::ImageView<std::uint8_t>, 2> outs{};
  std::array<PixelRect, 2> regions{};
  outs[c] = out;
  regions[c] = PixelRect::whole(rig_.cameras[c].width, rig_.cameras[c].height);
  draw_and_read(state, frame, outs, regions);
}

void Renderer::draw_and_read(const world::WorldState& state, std::int64_t frame,
                             const std::array<core::ImageView<std::uint8_t>, 2>& outs,
                             const std::array<PixelRect, 2>& regions) {
  Impl& r = *impl_;
  for (std::size_t i = 0; i < 2; ++i) {
    check_region(rig_.cameras[i], i, regions[i]);
    if (!regions[i].empty()) check_output(rig_.cameras[i], i, outs[i]);
  }
  const auto t0 = std::chrono::steady_clock::now();
  std::unique_lock<std::mutex> lock(gl_mutex());  // released before the sensor model
  r.ctx->make_current();
  const detail::GlApi& gl = r.gl;
  const SceneLayers& L = layers_;

  // The arm mesh follows the arm; rebuilt only when a link pose or the jaw changed.
  if ((L.arm || L.gripper) && (!r.arm_valid || !same_arm(r.arm_cached, state.arm)))
    r.rebuild_arm_mesh(state.arm);
  r.set_frame_state();
  Impl::DrawPass pass(r, L);
  if (r.background_stale(L)) pass.draw_background();
  r.restore_background(regions);
  const core::Mat4 X_WTrain = state.train.X_WTrain.matrix();
  for (std::size_t i = 0; i < 2; ++i) {
    const PixelRect drawn = r.drawn_region(i, regions[i]);
    if (drawn.empty()) continue;
    pass.set_camera(r.slots[i], drawn);
    pass.draw_moving(X_WTrain);
    if (L.shadows && !L.flat && (L.train || L.arm || L.gripper)) pass.draw_shadows(X_WTrain);
    times_.pixels += drawn.area();
  }
  gl.Disable(GL_SCISSOR_TEST);
  gl.Disable(GL_STENCIL_TEST);
  gl.Finish();  // the rasterisation (llvmpipe runs it here), timed apart from the read-back
  const auto t1 = std::chrono::steady_clock::now();
  r.read_back(regions, outs);
  if (const GLenum e = gl.GetError(); e != GL_NO_ERROR)
    throw core::Error("--gl", std::string(gl_backend_name(params_.gl)),
                      "GL error " + std::to_string(e) + " while rendering");
  lock.unlock();
  const auto t2 = std::chrono::steady_clock::now();
  for (std::size_t i = 0; i < 2; ++i) {
    if (regions[i].empty()) continue;
    // A distorting camera was read whole (read_slot): its sensor effects too.
    const core::PinholeCamera& cam = rig_.cameras[i];
    const PixelRect out_region =
        r.slots[i].distort ? PixelRect::whole(cam.width, cam.height) : regions[i];
    r.sensor.apply(static_cast<int>(i), frame, outs[i], out_region);
  }
  times_.gl_s += std::chrono::duration<double>(t1 - t0).count();
  times_.readback_s += std::chrono::duration<double>(t2 - t1).count();
  times_.sensor_s += seconds_since(t2);
  ++times_.calls;
}

}  // namespace trackgrasp::render
