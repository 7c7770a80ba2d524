// The Halide peer (halide_peer.hpp): the algorithm first (kernels.hpp's definitions as Funcs),
// then the schedules, then the pipelines bound to our planes.
#include "bench/halide_peer.hpp"

#include <Halide.h>

#include <algorithm>
#include <array>
#include <chrono>
#include <cstdio>
#include <map>
#include <span>

#include "trackgrasp/core/error.hpp"
#include "trackgrasp/pipe_emu/emulator.hpp"
#include "trackgrasp/pipe_emu/kernels.hpp"

namespace trackgrasp::bench {
namespace {

using Halide::Buffer;
using Halide::Expr;
using Halide::Func;
using Halide::ImageParam;
using Halide::RDom;
using Halide::Var;
using pipe_emu::Border;
using pipe_emu::PipeParams;
using pipe_emu::Profile;
using pipe_emu::SmoothKernel;
using pipe_emu::TemporalPair;

Expr u8(Expr e) { return Halide::cast<std::uint8_t>(std::move(e)); }
Expr u16(Expr e) { return Halide::cast<std::uint16_t>(std::move(e)); }
Expr i16(Expr e) { return Halide::cast<std::int16_t>(std::move(e)); }
Expr u32(Expr e) { return Halide::cast<std::uint32_t>(std::move(e)); }

// ---------------------------------------------------------------------------------------------
// The algorithm. x, y are pixel indices; every Func is defined on the whole plane and reads its
// inputs only inside the image (the boundary conditions clamp), so a schedule may compute any
// region of it.

struct Vars {
  Var x{"x"}, y{"y"}, l{"l"};
};

// `in` outside the image as Border says (kernels.hpp: replicate = nearest edge, zero = 0).
Func bounded(const ImageParam& in, Border border) {
  if (border == Border::kZero) return Halide::BoundaryConditions::constant_exterior(in, u8(0));
  return Halide::BoundaryConditions::repeat_edge(in);
}

// Stage 2: (Σ b(i) b(j) in(x+i, y+j) + half) >> shift, separable; `row` is the horizontal pass
// (u16: at most 16·255 for 5x5, the vertical sum at most 256·255 + 128).
struct Smooth {
  Func row{"smooth_row"}, out{"smooth"};
};
Smooth smooth_of(const Func& in, SmoothKernel kernel, const Vars& v) {
  Smooth s;
  const Var &x = v.x, &y = v.y;
  const auto w = [&](const Func& f, int dx, int dy) { return u16(f(x + dx, y + dy)); };
  if (kernel == SmoothKernel::kBinomial5x5) {
    s.row(x, y) = w(in, -2, 0) + 4 * w(in, -1, 0) + 6 * w(in, 0, 0) + 4 * w(in, 1, 0) + w(in, 2, 0);
    s.out(x, y) = u8((s.row(x, y - 2) + 4 * s.row(x, y - 1) + 6 * s.row(x, y) +
                      4 * s.row(x, y + 1) + s.row(x, y + 2) + 128) >>
                     8);
  } else {
    s.row(x, y) = w(in, -1, 0) + 2 * w(in, 0, 0) + w(in, 1, 0);
    s.out(x, y) = u8((s.row(x, y - 1) + 2 * s.row(x, y) + s.row(x, y + 1) + 8) >> 4);
  }
  return s;
}

// Stage 5: G = Sobel (vs = vertical [1 2 1] sums for Gx, hs = horizontal for Gy, i16: |G| ≤
// 1020); mag = min(255, |G| >> shift) (u16); I = sign(G)·mag (i16).
struct Sobel {
  Func vs{"sobel_v"}, hs{"sobel_h"}, magx{"mag_x"}, magy{"mag_y"}, ix{"ix"}, iy{"iy"};
};
Sobel sobel_of(const Func& in, int shift, const Vars& v) {
  Sobel s;
  const Var &x = v.x, &y = v.y;
  s.vs(x, y) = i16(in(x, y - 1)) + 2 * i16(in(x, y)) + i16(in(x, y + 1));
  s.hs(x, y) = i16(in(x - 1, y)) + 2 * i16(in(x, y)) + i16(in(x + 1, y));
  const Expr gx = s.vs(x + 1, y) - s.vs(x - 1, y);
  const Expr gy = s.hs(x, y + 1) - s.hs(x, y - 1);
  const auto mag = [shift](const Expr& g) {
    return Halide::min(u16(255), u16(Halide::abs(g)) >> u16(shift));
  };
  s.magx(x, y) = mag(gx);
  s.magy(x, y) = mag(gy);
  s.ix(x, y) = Halide::select(gx < 0, -i16(s.magx(x, y)), i16(s.magx(x, y)));
  s.iy(x, y) = Halide::select(gy < 0, -i16(s.magy(x, y)), i16(s.magy(x, y)));
  return s;
}

// Stage 6 from the magnitudes: D = min(255, |Ix| + |Iy|) (u16 values 0..255).
Expr denominator_of(const Expr& mag_x, const Expr& mag_y) {
  return Halide::min(u16(255), mag_x + mag_y);
}

// Stages 7–8 folded, exactly: V = min(255, ⌊(2K·It + D) / (2D)⌋) ≥ T for 1 ≤ T ≤ 255 ⟺ D ≥ 1,
// It ≥ it_floor and K·It + ⌊D/2⌋ ≥ D·T (every term fits u16: ≤ 255·255 + 127). T ≤ 0 passes
// everything (V ≥ 0); T ≥ 256 nothing (V ≤ 255).
Expr passes_threshold(const Expr& it, const Expr& d16, const PipeParams& p) {
  if (p.threshold <= 0) return Halide::Internal::const_true();
  if (p.threshold >= 256) return Halide::Internal::const_false();
  const Expr it16 = u16(it);
  return d16 >= u16(1) && it16 >= u16(p.it_floor) &&
         it16 * u16(p.lut_gain) + (d16 >> u16(1)) >= d16 * u16(p.threshold);
}

// 1 inside the w x h image, 0 outside (a vector compare: no clamped, gathered loads).
Expr inside(const Vars& v, const Expr& w, const Expr& h) {
  return v.x >= 0 && v.x < w && v.y >= 0 && v.y < h;
}

// Stage 9 on a 0/1 mask `m` that is 0 outside the image: 1 where the pixel and some
// 8-neighbour are set (outside the image counts as clear). `row_max` = max over (x−1..x+1, y).
struct Isolated {
  Func row_max{"mask_row_max"}, out{"isolated01"};
};
Isolated isolated_of(const Func& m, const Vars& v) {
  Isolated s;
  const Var &x = v.x, &y = v.y;
  s.row_max(x, y) = Halide::max(Halide::max(m(x - 1, y), m(x, y)), m(x + 1, y));
  const Expr neighbour = Halide::max(Halide::max(s.row_max(x, y - 1), s.row_max(x, y + 1)),
                                     Halide::max(m(x - 1, y), m(x + 1, y)));
  s.out(x, y) = m(x, y) & neighbour;
  return s;
}

// A 0/1 mask of `in` ≠ 0, 0 outside the image (reads clamped, so any region may be computed).
Func nonzero_of(const ImageParam& in, const Vars& v) {
  const Func clamped = Halide::BoundaryConditions::repeat_edge(in);
  Func nz("nonzero");
  nz(v.x, v.y) =
      Halide::select(inside(v, in.width(), in.height()) && clamped(v.x, v.y) != 0, u8(1), u8(0));
  return nz;
}

// Stages 10–11 from the 0/1 mask `iso` of stage 9, exactly: X = M & x is x where M = 255 (the
// 16-bit ramp's M·0x0101 = 0xFFFF likewise), so bin b ≥ 1 of the X histogram counts column b's
// set pixels and bin 0 holds the rest of W·H; Y likewise with rows. Bins wrap at 2^bin_bits.
// `lanes` is the width of the row partial sums (row_part(l, y) = Σ_k iso(k·lanes + l, y)).
struct Counts {
  Func col{"col_count"}, row_part{"row_part"}, row{"row_count"}, col_total{"col_total"},
      row_total{"row_total"}, hist_x{"hist_x"}, hist_y{"hist_y"};
  RDom ry, rk, rl;
};
Counts counts_of(const Func& iso, const Expr& w, const Expr& h, const PipeParams& p, int lanes,
                 const Vars& v) {
  Counts c;
  const Var &x = v.x, &y = v.y, &l = v.l;
  c.ry = RDom(0, h, "ry");
  c.col(x) = u16(0);  // H ≤ kMaxWideSide < 2^16
  c.col(x) += u16(iso(x, c.ry));
  c.rk = RDom(0, (w + lanes - 1) / lanes, "rk");
  c.row_part(l, y) = u16(0);
  c.row_part(l, y) += u16(iso(c.rk * lanes + l, y));  // iso is 0 beyond the image
  c.rl = RDom(0, lanes, "rl");
  c.row(y) = u16(0);
  c.row(y) += c.row_part(c.rl, y);
  const RDom rbx(1, w - 1, "rbx"), rby(1, h - 1, "rby");
  c.col_total() = u32(0);
  c.col_total() += u32(c.col(rbx));
  c.row_total() = u32(0);
  c.row_total() += u32(c.row(rby));
  const Expr mask = p.bin_bits() >= 32 ? Expr(0xFFFFFFFFu) : Expr((1u << p.bin_bits()) - 1u);
  const Expr all = u32(w * h);
  c.hist_x(x) = Halide::select(x == 0, all - c.col_total(), u32(c.col(x))) & mask;
  c.hist_y(y) = Halide::select(y == 0, all - c.row_total(), u32(c.row(y))) & mask;
  return c;
}

// ---------------------------------------------------------------------------------------------
// Schedules (bench/README.md, "The Halide peer", says what was tried). One thread: no loop is
// parallel. V8 / V16 = the target's native vector width in u8 / u16 lanes.

struct Widths {
  int v8, v16;
};

// Rows per strip of a stencil chain: the strip's u16 intermediates stay in L1 / L2
// (about 8K pixels per strip), at least 4 rows, at most 64.
int strip_rows(int width) { return std::clamp(8192 / std::max(width, 1), 4, 64); }

// A per-pixel output: rows of native vectors. The last vector of a row shifts inwards (it
// overlaps the one before), hence the peer's minimum size kMinSide.
void schedule_pointwise(Func f, const Vars& v, int lanes) { f.vectorize(v.x, lanes); }

void schedule_smooth(Smooth& s, const Vars& v, const Widths& wd, int width) {
  Var yo("yo"), yi("yi");
  s.out.split(v.y, yo, yi, strip_rows(width)).vectorize(v.x, wd.v8);
  // The row pass of the strip (and its halo rows) at once: faster here than sliding it down
  // the strip row by row (bench/README.md).
  s.row.compute_at(s.out, yo).vectorize(v.x, wd.v16);
}

void schedule_counts(Counts& c, const Vars& v, const Widths& wd) {
  c.col.compute_root().vectorize(v.x, wd.v16);
  c.col.update().reorder(v.x, c.ry).vectorize(v.x, wd.v16);
  c.row_part.compute_root().vectorize(v.l, wd.v16);
  c.row_part.update().reorder(v.l, c.rk, v.y).vectorize(v.l, wd.v16);
  c.row.compute_root();
  c.col_total.compute_root();
  c.row_total.compute_root();
}

// ---------------------------------------------------------------------------------------------
// Binding our planes to Halide buffers (no copy; the stride is kept).

template <typename T>
Buffer<T> wrap(core::ImageView<T> view) {
  const halide_dimension_t dims[2] = {
      {0, view.width, 1, 0},
      {0, view.height, static_cast<std::int32_t>(view.stride_bytes / sizeof(T)), 0}};
  return Buffer<T>(view.data, 2, dims);
}
// Halide only reads an input; its Buffer has no read-only pixel type, hence the cast.
template <typename T>
Buffer<T> wrap(core::ConstImageView<T> view) {
  return wrap(
      core::ImageView<T>{const_cast<T*>(view.data), view.width, view.height, view.stride_bytes});
}
Buffer<std::uint32_t> wrap(std::vector<std::uint32_t>& bins) {
  return Buffer<std::uint32_t>(bins.data(), static_cast<int>(bins.size()));
}
// Halide's Realization takes its buffers by non-const reference.
Halide::Realization realization(std::vector<Halide::Buffer<>> buffers) {
  return Halide::Realization(buffers);
}

double ms_since(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
}

}  // namespace

// ---------------------------------------------------------------------------------------------
// The compiled pipelines of one (params, size).

struct HalidePeer::Pipelines {
  // A pipeline and its inputs, in the order its binders feed them.
  struct Stage {
    Halide::Pipeline pipe;
    std::vector<ImageParam> inputs;
  };
  PipeParams params;
  int width = 0, height = 0;
  Halide::Target target;
  Widths wd{};
  Vars v;
  pipe_emu::NormalFlowLut lut_table;
  Buffer<std::uint8_t> lut_buffer;
  Stage ingest, measure;  // the whole cycle
  std::map<std::string, Stage, std::less<>> stages;
  double compile_ms = 0.0;

  Pipelines(const PipeParams& p, int w, int h)
      : params(p), width(w), height(h), lut_table(p.lut_gain, p.it_floor) {}

  ImageParam u8_input(const char* name) const { return ImageParam(Halide::UInt(8), 2, name); }
  void build_cycle();
  void build_stencil_stages();
  void build_pointwise_stages();
  void build_mask_stages();
  void compile_all();
};

void HalidePeer::Pipelines::build_cycle() {
  {  // ingest: stages 1–2, the frame's copy and its smoothed image (two outputs, one input)
    ImageParam in = u8_input("captured");
    Func copy("digitized");
    copy(v.x, v.y) = in(v.x, v.y);
    Smooth s = smooth_of(bounded(in, params.border), params.smooth_kernel, v);
    schedule_pointwise(copy, v, wd.v8);
    schedule_smooth(s, v, wd, width);
    ingest = {Halide::Pipeline({copy, s.out}), {in}};
  }
  // measure: stages 4–11 over row strips of the stage-9 mask; inputs I0, I1, I2.
  ImageParam i0 = u8_input("i0"), i1 = u8_input("i1"), i2 = u8_input("i2");
  const ImageParam& ta = params.temporal_pair == TemporalPair::kI1I2 ? i1 : i0;
  const ImageParam& tb = params.temporal_pair == TemporalPair::kI0I1 ? i1 : i2;
  const Expr w = i1.width(), h = i1.height();
  Sobel sob = sobel_of(bounded(i1, params.border), params.gradient_shift, v);
  // The mask is computed one pixel beyond the image (stage 9's neighbours), where it is 0; its
  // inputs are read clamped there.
  const Func ca = Halide::BoundaryConditions::repeat_edge(ta);
  const Func cb = Halide::BoundaryConditions::repeat_edge(tb);
  Func m01("m01");
  const Expr it = Halide::absd(ca(v.x, v.y), cb(v.x, v.y));
  m01(v.x, v.y) = Halide::select(
      inside(v, w, h) &&
          passes_threshold(it, denominator_of(sob.magx(v.x, v.y), sob.magy(v.x, v.y)), params),
      u8(1), u8(0));
  Isolated iso = isolated_of(m01, v);
  Counts c = counts_of(iso.out, w, h, params, wd.v16, v);
  // The stencil chain, fused per strip of S rows: Sobel sums and the thresholded mask of the
  // strip (plus its halo) are computed at the strip, stage 9 writes the strip of the mask.
  Var yo("yo"), yi("yi");
  iso.out.compute_root().split(v.y, yo, yi, strip_rows(width)).vectorize(v.x, wd.v8);
  m01.compute_at(iso.out, yo).vectorize(v.x, wd.v8);
  sob.vs.compute_at(iso.out, yo).vectorize(v.x, wd.v16);
  sob.hs.compute_at(iso.out, yo).vectorize(v.x, wd.v16);
  iso.row_max.compute_at(iso.out, yo).vectorize(v.x, wd.v8);
  schedule_counts(c, v, wd);
  measure = {Halide::Pipeline({c.hist_x, c.hist_y}), {i0, i1, i2}};
}

// Stages 2 and 5 alone (the stencils).
void HalidePeer::Pipelines::build_stencil_stages() {
  {
    ImageParam in = u8_input("digitized");
    Smooth s = smooth_of(bounded(in, params.border), params.smooth_kernel, v);
    schedule_smooth(s, v, wd, width);
    stages["smooth"] = {Halide::Pipeline(s.out), {in}};
  }
  ImageParam in = u8_input("i1");
  Sobel s = sobel_of(bounded(in, params.border), params.gradient_shift, v);
  for (Func f : {s.ix, s.iy}) {
    Var yo("yo"), yi("yi");
    f.split(v.y, yo, yi, strip_rows(width)).vectorize(v.x, wd.v16);
  }
  s.vs.compute_at(s.ix, Var("yo")).vectorize(v.x, wd.v16);
  s.hs.compute_at(s.iy, Var("yo")).vectorize(v.x, wd.v16);
  stages["spatial"] = {Halide::Pipeline({s.ix, s.iy}), {in}};
}

// Stages 1, 4, 6, 7, 8 and 10 alone (per pixel).
void HalidePeer::Pipelines::build_pointwise_stages() {
  const Var &x = v.x, &y = v.y;
  const auto one = [&](const char* name, std::vector<ImageParam> in, Func f, int lanes) {
    schedule_pointwise(f, v, lanes);
    stages[name] = {Halide::Pipeline(f), std::move(in)};
  };
  {
    ImageParam in = u8_input("captured");
    Func f("digitize");
    f(x, y) = in(x, y);
    one("digitize", {in}, f, wd.v8);
  }
  {
    ImageParam a = u8_input("a"), b = u8_input("b");
    Func f("temporal");
    f(x, y) = Halide::absd(a(x, y), b(x, y));
    one("temporal", {a, b}, f, wd.v8);
  }
  {
    ImageParam ix(Halide::Int(16), 2, "ix"), iy(Halide::Int(16), 2, "iy");
    Func f("denominator");
    f(x, y) = u8(denominator_of(u16(Halide::abs(ix(x, y))), u16(Halide::abs(iy(x, y)))));
    one("denominator", {ix, iy}, f, wd.v16);
  }
  {
    // Stage 7 as the PIPE does it: one read of the 64K table at It·256 + D.
    ImageParam it = u8_input("it"), d = u8_input("d");
    Func f("lut");
    f(x, y) = lut_buffer(Halide::cast<std::int32_t>(it(x, y)) * 256 + d(x, y));
    one("lut", {it, d}, f, wd.v8);
  }
  {
    ImageParam vin = u8_input("v");
    Func f("threshold");
    f(x, y) = Halide::select(u16(vin(x, y)) >= u16(params.threshold), u8(255), u8(0));
    one("threshold", {vin}, f, wd.v8);
  }
  ImageParam m = u8_input("isolated");
  Func rx("ramp_x"), ry("ramp_y");
  if (params.profile == Profile::kWide) {
    rx(x, y) = (u16(m(x, y)) * u16(0x0101)) & u16(x);
    ry(x, y) = (u16(m(x, y)) * u16(0x0101)) & u16(y);
  } else {
    rx(x, y) = m(x, y) & u8(x);
    ry(x, y) = m(x, y) & u8(y);
  }
  const int lanes = params.profile == Profile::kWide ? wd.v16 : wd.v8;
  schedule_pointwise(rx, v, lanes);
  schedule_pointwise(ry, v, lanes);
  stages["ramp_and"] = {Halide::Pipeline({rx, ry}), {m}};
}

// Stages 9 and 11 alone, and "centroid" (10–11 from the mask).
void HalidePeer::Pipelines::build_mask_stages() {
  const Var &x = v.x, &y = v.y;
  {
    ImageParam m = u8_input("m");
    Func nz = nonzero_of(m, v), out("isolated");
    Isolated iso = isolated_of(nz, v);
    out(x, y) = iso.out(x, y) * u8(255);
    Var yo("yo"), yi("yi");
    out.split(y, yo, yi, strip_rows(width)).vectorize(x, wd.v8);
    nz.compute_at(out, yo).vectorize(x, wd.v8);
    iso.row_max.compute_at(out, yo).vectorize(x, wd.v8);
    stages["isolated"] = {Halide::Pipeline(out), {m}};
  }
  {
    // A plain histogram of each ramp image: bins[v] += 1 for v < bins (the wide ramps are u16).
    const Halide::Type t = params.profile == Profile::kWide ? Halide::UInt(16) : Halide::UInt(8);
    ImageParam ix(t, 2, "ramp_x"), iy(t, 2, "ramp_y");
    std::vector<Func> outs;
    for (const auto& [img, bins] :
         {std::pair{ix, params.bins_x(width)}, std::pair{iy, params.bins_y(height)}}) {
      Func hist(std::string("hist_") + img.name()), out(std::string("hist_out_") + img.name());
      const RDom r(0, img.width(), 0, img.height());
      const Expr value = Halide::cast<std::int32_t>(img(r.x, r.y));
      hist(x) = u32(0);
      hist(Halide::clamp(value, 0, bins - 1)) += Halide::select(value < bins, u32(1), u32(0));
      const Expr mask =
          params.bin_bits() >= 32 ? Expr(0xFFFFFFFFu) : Expr((1u << params.bin_bits()) - 1u);
      out(x) = hist(x) & mask;
      hist.compute_root();
      outs.push_back(out);
    }
    stages["histogram"] = {Halide::Pipeline(outs), {ix, iy}};
  }
  ImageParam m = u8_input("isolated");
  // 0 outside: the counts read past the image (bins beyond W, the last row partial sum).
  Func nz = nonzero_of(m, v);
  nz.compute_root().vectorize(x, wd.v8);
  Counts c = counts_of(nz, m.width(), m.height(), params, wd.v16, v);
  schedule_counts(c, v, wd);
  stages["centroid"] = {Halide::Pipeline({c.hist_x, c.hist_y}), {m}};
}

void HalidePeer::Pipelines::compile_all() {
  const auto t0 = std::chrono::steady_clock::now();
  target = Halide::get_host_target();
  wd = {target.natural_vector_size<std::uint8_t>(), target.natural_vector_size<std::uint16_t>()};
  lut_buffer = Buffer<std::uint8_t>(const_cast<std::uint8_t*>(lut_table.table().data()), 65536);
  build_cycle();
  build_stencil_stages();
  build_pointwise_stages();
  build_mask_stages();
  ingest.pipe.compile_jit(target);
  measure.pipe.compile_jit(target);
  for (auto& [name, s] : stages) s.pipe.compile_jit(target);
  compile_ms = ms_since(t0);
}

HalidePeer::HalidePeer(const PipeParams& params, int width, int height)
    : p_(std::make_unique<Pipelines>(params, width, height)) {
  pipe_emu::validate(params, width, height, "halide");
  if (width < kMinSide || height < kMinSide)
    throw core::Error("halide", std::to_string(width) + "x" + std::to_string(height),
                      "expected at least " + std::to_string(kMinSide) + " px each side");
  try {
    p_->compile_all();
  } catch (const Halide::Error& e) {
    throw core::Error("halide", "pipeline", std::string("compiles; Halide said: ") + e.what());
  }
}
HalidePeer::~HalidePeer() = default;
const PipeParams& HalidePeer::params() const { return p_->params; }
int HalidePeer::width() const { return p_->width; }
int HalidePeer::height() const { return p_->height; }
double HalidePeer::compile_ms() const { return p_->compile_ms; }
std::string HalidePeer::target() const { return p_->target.to_string(); }
// Halide.h has no version macro; CMake passes find_package's Halide_VERSION.
std::string HalidePeer::version() { return TRACKGRASP_HALIDE_VERSION; }
std::string HalidePeer::host_target() { return Halide::get_host_target().to_string(); }

// ---------------------------------------------------------------------------------------------
// Running bound pipelines.

namespace {

// A pipeline with its input buffers and its output Realization, all made once.
class BoundStage final : public HalideStageRun {
 public:
  BoundStage(HalidePeer::Pipelines::Stage& stage, std::vector<Halide::Buffer<>> inputs,
             std::vector<Halide::Buffer<>> outputs)
      : stage_(stage), inputs_(std::move(inputs)), outputs_(realization(std::move(outputs))) {}
  void run() override {
    for (std::size_t i = 0; i < inputs_.size(); ++i) stage_.inputs[i].set(inputs_[i]);
    stage_.pipe.realize(outputs_);
  }

 private:
  HalidePeer::Pipelines::Stage& stage_;
  std::vector<Halide::Buffer<>> inputs_;
  Halide::Realization outputs_;
};

}  // namespace

std::unique_ptr<HalideStageRun> HalidePeer::bind_stage(std::string_view stage,
                                                       const pipe_emu::StageImages& in,
                                                       pipe_emu::StageImages& out) const {
  const auto found = p_->stages.find(stage);
  if (found == p_->stages.end())
    throw core::Error("halide", std::string(stage), "expected a kernel stage or centroid");
  const bool wide = p_->params.profile == Profile::kWide;
  const TemporalPair pair = p_->params.temporal_pair;
  std::vector<Halide::Buffer<>> i, o;
  if (stage == "digitize") {
    i = {wrap(in.digitized[2].cview())}, o = {wrap(out.digitized[2].view())};
  } else if (stage == "smooth") {
    i = {wrap(in.digitized[2].cview())}, o = {wrap(out.smoothed[2].view())};
  } else if (stage == "temporal") {
    i = {wrap(in.smoothed[pair == TemporalPair::kI1I2 ? 1 : 0].cview()),
         wrap(in.smoothed[pair == TemporalPair::kI0I1 ? 1 : 2].cview())};
    o = {wrap(out.it.view())};
  } else if (stage == "spatial") {
    i = {wrap(in.smoothed[1].cview())}, o = {wrap(out.ix.view()), wrap(out.iy.view())};
  } else if (stage == "denominator") {
    i = {wrap(in.ix.cview()), wrap(in.iy.cview())}, o = {wrap(out.d.view())};
  } else if (stage == "lut") {
    i = {wrap(in.it.cview()), wrap(in.d.cview())}, o = {wrap(out.v.view())};
  } else if (stage == "threshold") {
    i = {wrap(in.v.cview())}, o = {wrap(out.m.view())};
  } else if (stage == "isolated") {
    i = {wrap(in.m.cview())}, o = {wrap(out.isolated.view())};
  } else if (stage == "ramp_and") {
    i = {wrap(in.isolated.cview())};
    o = wide ? std::vector<Halide::Buffer<>>{wrap(out.ramp_x16.view()), wrap(out.ramp_y16.view())}
             : std::vector<Halide::Buffer<>>{wrap(out.ramp_x8.view()), wrap(out.ramp_y8.view())};
  } else if (stage == "histogram") {
    i = wide ? std::vector<Halide::Buffer<>>{wrap(in.ramp_x16.cview()), wrap(in.ramp_y16.cview())}
             : std::vector<Halide::Buffer<>>{wrap(in.ramp_x8.cview()), wrap(in.ramp_y8.cview())};
    o = {wrap(out.hist.x), wrap(out.hist.y)};
  } else {  // centroid
    i = {wrap(in.isolated.cview())}, o = {wrap(out.hist.x), wrap(out.hist.y)};
  }
  return std::make_unique<BoundStage>(found->second, std::move(i), std::move(o));
}

// ---------------------------------------------------------------------------------------------
// One camera's cycle.

struct HalideCamera::State {
  explicit State(const HalidePeer& peer)
      : p(peer.pipelines()),
        hist(p.params, p.width, p.height),
        hist_out(realization({wrap(hist.x), wrap(hist.y)})) {
    for (std::size_t k = 0; k < 3; ++k) {
      digitized[k].reset(p.width, p.height);
      smoothed[k].reset(p.width, p.height);
      smoothed_buf[k] = wrap(smoothed[k].view());
      ingest_out.push_back(realization({wrap(digitized[k].view()), smoothed_buf[k]}));
    }
  }
  HalidePeer::Pipelines& p;
  std::array<core::Plane<std::uint8_t>, 3> digitized, smoothed;  // slot = ingest count mod 3
  std::array<Halide::Buffer<>, 3> smoothed_buf;
  std::vector<Halide::Realization> ingest_out;
  Buffer<std::uint8_t> captured;  // its host pointer is the frame of the current ingest
  pipe_emu::Histograms hist;
  Halide::Realization hist_out;
  long ingested = 0;
};

HalideCamera::HalideCamera(const HalidePeer& peer) : s_(std::make_unique<State>(peer)) {}
HalideCamera::~HalideCamera() = default;
HalideCamera::HalideCamera(HalideCamera&&) noexcept = default;
bool HalideCamera::ready() const { return s_->ingested >= 3; }
const pipe_emu::Histograms& HalideCamera::histograms() const { return s_->hist; }

void HalideCamera::ingest(core::ConstImageView<std::uint8_t> captured) {
  State& s = *s_;
  if (captured.width != s.p.width || captured.height != s.p.height)
    throw core::Error("halide", "frame", "expected the peer's size");
  // One Buffer header per stride, made on first use; later frames only change its pointer.
  const auto stride = static_cast<std::int32_t>(captured.stride_bytes);
  if (!s.captured.defined() || s.captured.dim(1).stride() != stride) s.captured = wrap(captured);
  s.captured.raw_buffer()->host = const_cast<std::uint8_t*>(captured.data);
  const auto slot = static_cast<std::size_t>(s.ingested % 3);
  s.p.ingest.inputs[0].set(s.captured);
  s.p.ingest.pipe.realize(s.ingest_out[slot]);
  ++s.ingested;
}

pipe_emu::Centroid HalideCamera::measure() {
  State& s = *s_;
  // The newest frame is slot (ingested − 1) mod 3; I0 is two older.
  for (long age = 0; age < 3; ++age)
    s.p.measure.inputs[static_cast<std::size_t>(2 - age)].set(
        s.smoothed_buf[static_cast<std::size_t>((s.ingested - 1 - age) % 3)]);
  s.p.measure.pipe.realize(s.hist_out);
  return pipe_emu::centroid_from_histograms(s.hist);  // stage 12 (host)
}

// ---------------------------------------------------------------------------------------------
// The bit-exactness check.

namespace {

template <typename T>
void compare(const char* what, core::ConstImageView<T> ref, core::ConstImageView<T> got,
             std::vector<std::string>& out) {
  long bad = 0;
  int fx = -1, fy = -1;
  for (int y = 0; y < ref.height; ++y)
    for (int x = 0; x < ref.width; ++x)
      if (ref.row(y)[x] != got.row(y)[x] && bad++ == 0) fx = x, fy = y;
  if (bad == 0) return;
  char line[200];
  std::snprintf(line, sizeof line, "%s: %ld pixels differ, first at (%d, %d): ref %d, halide %d",
                what, bad, fx, fy, int{ref.row(fy)[fx]}, int{got.row(fy)[fx]});
  out.emplace_back(line);
}

void compare_bins(const char* what, const std::vector<std::uint32_t>& ref,
                  const std::vector<std::uint32_t>& got, std::vector<std::string>& out) {
  for (std::size_t b = 0; b < ref.size(); ++b) {
    if (b < got.size() && ref[b] == got[b]) continue;
    out.push_back(std::string(what) + ": bin " + std::to_string(b) + " differs: ref " +
                  std::to_string(ref[b]));
    return;
  }
}

void compare_hist(const char* what, const pipe_emu::Histograms& ref,
                  const pipe_emu::Histograms& got, std::vector<std::string>& out) {
  compare_bins((std::string(what) + " hist x").c_str(), ref.x, got.x, out);
  compare_bins((std::string(what) + " hist y").c_str(), ref.y, got.y, out);
}

// The scalar reference's stage images of the measurement of the last three `frames`.
pipe_emu::StageImages reference_stages(
    const HalidePeer& peer, const std::vector<core::ConstImageView<std::uint8_t>>& frames) {
  pipe_emu::StageImages ref(peer.params(), peer.width(), peer.height());
  pipe_emu::PipeEmulator pipe(peer.params(), peer.width(), peer.height(),
                              {.cameras = 1, .backend = pipe_emu::BackendKind::kScalar});
  for (std::size_t k = 0; k < frames.size(); ++k)
    pipe.step(std::span(&frames[k], 1), k + 1 == frames.size()
                                            ? std::span<pipe_emu::StageImages>(&ref, 1)
                                            : std::span<pipe_emu::StageImages>());
  return ref;
}

}  // namespace

std::vector<std::string> check_halide_peer(
    const HalidePeer& peer, const std::vector<core::ConstImageView<std::uint8_t>>& frames) {
  if (frames.size() < 3) throw core::Error("halide", "frames", "expected >= 3 for a measurement");
  const pipe_emu::StageImages ref = reference_stages(peer, frames);
  const bool wide = peer.params().profile == Profile::kWide;
  std::vector<std::string> bad;
  pipe_emu::StageImages got(peer.params(), peer.width(), peer.height());
  const auto run = [&](const char* stage) { peer.bind_stage(stage, ref, got)->run(); };
  run("digitize");
  compare("digitize", ref.digitized[2].cview(), got.digitized[2].cview(), bad);
  run("smooth");
  compare("smooth", ref.smoothed[2].cview(), got.smoothed[2].cview(), bad);
  run("temporal");
  compare("temporal", ref.it.cview(), got.it.cview(), bad);
  run("spatial");
  compare("spatial ix", ref.ix.cview(), got.ix.cview(), bad);
  compare("spatial iy", ref.iy.cview(), got.iy.cview(), bad);
  run("denominator");
  compare("denominator", ref.d.cview(), got.d.cview(), bad);
  run("lut");
  compare("lut", ref.v.cview(), got.v.cview(), bad);
  run("threshold");
  compare("threshold", ref.m.cview(), got.m.cview(), bad);
  run("isolated");
  compare("isolated", ref.isolated.cview(), got.isolated.cview(), bad);
  run("ramp_and");
  if (wide) {
    compare("ramp_and x", ref.ramp_x16.cview(), got.ramp_x16.cview(), bad);
    compare("ramp_and y", ref.ramp_y16.cview(), got.ramp_y16.cview(), bad);
  } else {
    compare("ramp_and x", ref.ramp_x8.cview(), got.ramp_x8.cview(), bad);
    compare("ramp_and y", ref.ramp_y8.cview(), got.ramp_y8.cview(), bad);
  }
  run("histogram");
  compare_hist("histogram", ref.hist, got.hist, bad);
  run("centroid");
  compare_hist("centroid", ref.hist, got.hist, bad);
  HalideCamera cam(peer);
  for (const auto& f : frames) cam.ingest(f);
  cam.measure();
  compare_hist("cycle", ref.hist, cam.histograms(), bad);
  return bad;
}

}  // namespace trackgrasp::bench
