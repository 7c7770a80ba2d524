// `trackgrasp bench render` (render_report.hpp).
#include "bench/render_report.hpp"

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <ctime>
#include <fstream>
#include <memory>
#include <nlohmann/json.hpp>
#include <thread>

#include "bench/machine_info.hpp"
#include "trackgrasp/control/puma560.hpp"
#include "trackgrasp/core/error.hpp"
#include "trackgrasp/core/image.hpp"
#include "trackgrasp/render/default_rig.hpp"
#include "trackgrasp/render/renderer.hpp"
#include "trackgrasp/world/world.hpp"

namespace trackgrasp::bench {
namespace {

using Clock = std::chrono::steady_clock;

// One configuration: a renderer and the frames it writes into.
struct Workload {
  world::WorldParams world = world::default_world_params();
  world::Track track{world.track};
  world::ArmState arm;
  std::unique_ptr<render::Renderer> renderer;
  core::Plane<std::uint8_t> left, right;
  std::int64_t cycle = 0;

  Workload(render::GlBackend gl, int side, int msaa, bool sensor) {
    render::RenderParams p;
    p.gl = gl;
    p.msaa_samples = msaa;
    p.width = p.height = side;
    if (!sensor) p.sensor.noise_sigma_grey = p.sensor.gain_flicker = 0.0;
    const auto& q = p.arm_q_rad;
    arm = world::arm_state_from_links(world.X_WS, control::puma560_link_poses(q),
                                      world.gripper_length_m, q, p.jaw_opening_m);
    renderer = std::make_unique<render::Renderer>(world, render::default_rig(world, side, side), p);
    left.reset(side, side);
    right.reset(side, side);
  }
  void step() {
    const auto s = world::world_state_at(world, track, core::cycles_to_ticks(cycle), arm);
    renderer->render_stereo(s, cycle, left.view(), right.view());
    ++cycle;
  }
};

struct Timing {
  double median = 0, min = 0, max = 0;
  long per_batch = 0;
};

Timing time_workload(Workload& w, int batches, double min_batch_ms) {
  w.step();  // the static background and the shader variants
  // Warm-up, which also sizes a batch.
  long n = 0;
  const auto t0 = Clock::now();
  double ms = 0;
  while (ms < std::max(20.0, min_batch_ms / 2)) {
    w.step();
    ++n;
    ms = std::chrono::duration<double, std::milli>(Clock::now() - t0).count();
  }
  const long per_batch = std::max(1L, static_cast<long>(n * min_batch_ms / ms + 0.5));
  std::vector<double> us;
  for (int b = 0; b < batches; ++b) {
    const auto s = Clock::now();
    for (long i = 0; i < per_batch; ++i) w.step();
    us.push_back(std::chrono::duration<double, std::micro>(Clock::now() - s).count() / per_batch);
  }
  std::sort(us.begin(), us.end());
  return {us[us.size() / 2], us.front(), us.back(), per_batch};
}

}  // namespace

RenderReport run_render_bench(const RenderBenchOptions& options, std::ostream* progress) {
  RenderReport r;
  r.trackgrasp_version = trackgrasp_version();
  r.date_utc = utc_now_iso8601();
  r.cpu_model = cpu_model();
  r.logical_cpus = static_cast<int>(std::thread::hardware_concurrency());
  if (const char* lp = std::getenv("LP_NUM_THREADS")) r.lp_num_threads = lp;
  r.load_average_start = load_average_1min();
  r.quick = options.quick;
  r.batches = options.quick ? 3 : 9;
  r.min_batch_ms = options.quick ? 20.0 : 60.0;

  for (const render::GlBackend gl : {render::GlBackend::kOsmesa, render::GlBackend::kEgl}) {
    RenderBackendInfo info;
    info.backend = std::string(render::gl_backend_name(gl));
    try {
      const auto ctx = render::GlContext::create(gl);
      info.available = true;
      info.vendor = ctx->info().vendor;
      info.renderer = ctx->info().renderer;
      info.version = ctx->info().version;
    } catch (const core::Error& e) {
      info.error = e.what();
    }
    r.backends.push_back(info);
    if (!info.available) continue;
    for (const int side : options.sizes) {
      for (const int msaa : options.msaa) {
        RenderRecord rec;
        rec.backend = info.backend;
        rec.side = side;
        rec.msaa = msaa;
        {
          Workload w(gl, side, msaa, /*sensor=*/false);
          const Timing t = time_workload(w, r.batches, r.min_batch_ms);
          rec.us_per_cycle = t.median;
          rec.us_min = t.min;
          rec.us_max = t.max;
          rec.cycles_per_batch = t.per_batch;
        }
        {
          Workload w(gl, side, msaa, /*sensor=*/true);
          rec.us_with_sensor = time_workload(w, r.batches, r.min_batch_ms).median;
        }
        if (progress)
          *progress << "bench render: " << rec.backend << " " << side << "x" << side << " msaa "
                    << msaa << ": " << fmt("%.0f", rec.us_per_cycle) << " us per cycle\n";
        r.records.push_back(rec);
      }
    }
  }
  for (const auto& b : r.backends) {
    RenderTarget t;
    t.backend = b.backend;
    for (const auto& rec : r.records)
      if (rec.backend == b.backend && rec.side == 256 && rec.msaa == 0)
        t.measured_us = rec.us_per_cycle;
    if (!b.available)
      t.note = "backend unavailable: " + b.error;
    else if (!t.measured_us)
      t.note = "256x256 at msaa 0 was not measured in this run";
    t.met = t.measured_us && *t.measured_us <= kRenderTargetUs;
    r.targets.push_back(t);
  }
  r.load_average_end = load_average_1min();
  return r;
}

void print_render_table(const RenderReport& r, std::ostream& out) {
  out << "trackgrasp bench render — both cameras of the default scene per 1/60 s cycle\n";
  out << "machine: " << r.cpu_model << ", " << r.logical_cpus << " logical CPUs, load average "
      << fmt("%.2f", r.load_average_start) << " -> " << fmt("%.2f", r.load_average_end)
      << (r.lp_num_threads.empty() ? "" : ", LP_NUM_THREADS=" + r.lp_num_threads) << "\n";
  for (const auto& b : r.backends)
    out << "gl " << b.backend << ": "
        << (b.available ? b.renderer + " | " + b.version : "unavailable (" + b.error + ")") << "\n";
  out << "timing: median of " << r.batches << " batches of >= " << fmt("%.0f", r.min_batch_ms)
      << " ms (min..max in brackets); headroom = (1/60 s) / time\n\n";
  char line[256];
  std::snprintf(line, sizeof line, "%-7s %-10s %5s %26s %9s %16s %9s\n", "gl", "size", "msaa",
                "render+read us/cycle", "headroom", "+sensor us/cycle", "headroom");
  out << line;
  for (const auto& rec : r.records) {
    const std::string size = std::to_string(rec.side) + "x" + std::to_string(rec.side);
    const std::string spread = fmt("%.0f", rec.us_per_cycle) + " [" + fmt("%.0f", rec.us_min) +
                               ".." + fmt("%.0f", rec.us_max) + "]";
    std::snprintf(line, sizeof line, "%-7s %-10s %5d %26s %8.1fx %16.0f %8.1fx\n",
                  rec.backend.c_str(), size.c_str(), rec.msaa, spread.c_str(),
                  kRenderCycleBudgetUs / rec.us_per_cycle, rec.us_with_sensor,
                  kRenderCycleBudgetUs / rec.us_with_sensor);
    out << line;
  }
  out << "\ntarget: both cameras at 256x256 (msaa 0) in <= " << fmt("%.0f", kRenderTargetUs)
      << " us per cycle (>= 11x real time)\n";
  for (const auto& t : r.targets)
    out << "  " << t.backend << ": "
        << (t.measured_us ? fmt("%.0f us", *t.measured_us) + (t.met ? "  met" : "  NOT met")
                          : std::string("not measured"))
        << (t.note.empty() ? "" : "  (" + t.note + ")") << "\n";
}

std::string render_report_json(const RenderReport& r) {
  nlohmann::json j;
  j["benchmark"] = "render";
  j["trackgrasp_version"] = r.trackgrasp_version;
  j["date_utc"] = r.date_utc;
  j["machine"] = {{"cpu_model", r.cpu_model},
                  {"logical_cpus", r.logical_cpus},
                  {"lp_num_threads", r.lp_num_threads},
                  {"load_average_start", r.load_average_start},
                  {"load_average_end", r.load_average_end}};
  j["timing"] = {{"method",
                  "steady_clock around batches of back-to-back cycles; median of the "
                  "batch means"},
                 {"batches", r.batches},
                 {"min_batch_ms", r.min_batch_ms},
                 {"quick", r.quick}};
  j["workload"] =
      "render::Renderer::render_stereo of the default scene, default rig scaled to "
      "the size, arm at world::kHoverPoseQ, the train moving";
  j["budget_us"] = kRenderCycleBudgetUs;
  nlohmann::json backends = nlohmann::json::array();
  for (const auto& b : r.backends)
    backends.push_back({{"backend", b.backend},
                        {"available", b.available},
                        {"gl_vendor", b.vendor},
                        {"gl_renderer", b.renderer},
                        {"gl_version", b.version},
                        {"error", b.error}});
  j["backends"] = backends;
  nlohmann::json recs = nlohmann::json::array();
  for (const auto& rec : r.records)
    recs.push_back({{"backend", rec.backend},
                    {"width", rec.side},
                    {"height", rec.side},
                    {"msaa", rec.msaa},
                    {"cameras", 2},
                    {"us_per_cycle", rec.us_per_cycle},
                    {"us_min", rec.us_min},
                    {"us_max", rec.us_max},
                    {"headroom", kRenderCycleBudgetUs / rec.us_per_cycle},
                    {"us_per_cycle_with_sensor", rec.us_with_sensor},
                    {"cycles_per_batch", rec.cycles_per_batch}});
  j["records"] = recs;
  nlohmann::json targets = nlohmann::json::array();
  for (const auto& t : r.targets) {
    nlohmann::json tj = {
        {"name", "render_256_both_cameras"}, {"backend", t.backend}, {"comparison", "<="},
        {"limit_us", kRenderTargetUs},       {"met", t.met},         {"note", t.note}};
    tj["measured_us"] = t.measured_us ? nlohmann::json(*t.measured_us) : nlohmann::json(nullptr);
    targets.push_back(tj);
  }
  j["targets"] = targets;
  return j.dump(2) + "\n";
}

}  // namespace trackgrasp::bench
