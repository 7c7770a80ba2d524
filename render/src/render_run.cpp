// `trackgrasp render` as a function (render_run.hpp).
#include "trackgrasp/render/render_run.hpp"

#include <unistd.h>

#include <algorithm>
#include <array>
#include <chrono>
#include <cstdio>
#include <memory>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/videoio.hpp>
#include <string>

#include "trackgrasp/core/atomic_file.hpp"
#include "trackgrasp/core/camera_info.hpp"
#include "trackgrasp/core/error.hpp"
#include "trackgrasp/core/ticks.hpp"
#include "trackgrasp/render/atomic_video.hpp"

namespace trackgrasp::render {
namespace {

namespace fs = std::filesystem;

std::string frame_name(int camera, std::int64_t cycle, std::int64_t cycles) {
  // Six digits, more when the run needs them, so that names sort in cycle order.
  const std::size_t digits = std::max<std::size_t>(6, std::to_string(cycles - 1).size());
  std::string n = std::to_string(cycle);
  if (n.size() < digits) n.insert(0, digits - n.size(), '0');
  return "cam" + std::to_string(camera) + "_" + n + ".png";
}

// What the request itself must hold (the renderer checks the rest): cycles 1..1e8, camera
// −1..1, an output folder that is not a file.
void check_request(const RenderRunRequest& req) {
  if (req.cycles < 1 || req.cycles > 100'000'000)
    throw core::Error("--cycles", std::to_string(req.cycles), "expected 1..100000000");
  if (req.camera < -1 || req.camera > 1)
    throw core::Error("--camera", std::to_string(req.camera), "expected 0, 1 or all");
  if (req.out_dir.empty()) throw core::Error("--out", "", "expected a folder");
  std::error_code ec;
  if (fs::exists(req.out_dir, ec) && !fs::is_directory(req.out_dir, ec))
    throw core::Error("--out", req.out_dir.string(), "is a file (expected a folder)");
}

// Camera i's frame of cycle c: the next frame of `video` when there is one, else
// out_dir/camI_CCCCCC.png, written atomically and appended to `pngs`.
void write_frame(const RenderRunRequest& req, int i, std::int64_t c, const cv::Mat& grey,
                 AtomicVideo* video, std::vector<fs::path>& pngs) {
  if (video != nullptr) {
    video->write(grey);
    return;
  }
  std::vector<std::uint8_t> png;
  if (!cv::imencode(".png", grey, png))
    throw core::Error("--out", req.out_dir.string(), "PNG encoding failed");
  const fs::path file = req.out_dir / frame_name(i, c, req.cycles);
  core::write_file_atomically(file, png);
  pngs.push_back(file);
}

// Cycle c's row of ground_truth.csv: cycle, t_s, the train's position (m) and heading (rad),
// the six joint angles (rad).
void write_truth_row(std::ostream& csv, std::int64_t c, const world::WorldState& state) {
  char row[512];
  const auto& tr = state.train;
  std::snprintf(row, sizeof row, "%lld,%.9f,%.9g,%.9g,%.9g,%.9g", static_cast<long long>(c),
                core::cycles_to_seconds(c), tr.X_WTrain.translation().x(),
                tr.X_WTrain.translation().y(), tr.X_WTrain.translation().z(),
                tr.track_point.heading_rad);
  csv << row;
  for (const double q : state.arm.q) {
    std::snprintf(row, sizeof row, ",%.9g", q);
    csv << row;
  }
  csv << '\n';
}

}  // namespace

RenderRunSummary run_render(const RenderRunRequest& req) {
  check_request(req);
  // Everything that can fail on input fails here, before the first file.
  Renderer renderer(req.world, req.rig, req.params);
  (void)core::rectify_stereo(req.rig);  // what write_stereo_files needs, checked before any file
  const world::Track track(req.world.track);
  std::error_code ec;
  fs::create_directories(req.out_dir, ec);
  if (ec)
    throw core::Error("--out", req.out_dir.string(), "cannot create the folder: " + ec.message());

  RenderRunSummary summary;
  summary.gl = renderer.gl_info();
  const bool want[2] = {req.camera != 1, req.camera != 0};
  std::array<core::Plane<std::uint8_t>, 2> frames;
  for (int i = 0; i < 2; ++i)
    frames[static_cast<std::size_t>(i)].reset(req.rig.cameras[static_cast<std::size_t>(i)].width,
                                              req.rig.cameras[static_cast<std::size_t>(i)].height);
  std::array<std::unique_ptr<AtomicVideo>, 2> videos;
  if (req.video)
    for (int i = 0; i < 2; ++i)
      if (want[i])
        videos[static_cast<std::size_t>(i)] = std::make_unique<AtomicVideo>(
            req.out_dir / ("cam" + std::to_string(i) + ".avi"),
            req.rig.cameras[static_cast<std::size_t>(i)].width,
            req.rig.cameras[static_cast<std::size_t>(i)].height, /*colour=*/false);

  core::AtomicFile csv(req.out_dir / "ground_truth.csv");
  csv.stream() << "cycle,t_s,train_x_m,train_y_m,train_z_m,train_heading_rad,"
                  "q1_rad,q2_rad,q3_rad,q4_rad,q5_rad,q6_rad\n";
  double render_s = 0.0;
  std::vector<fs::path> pngs;
  for (std::int64_t c = 0; c < req.cycles; ++c) {
    const world::WorldState state =
        world::world_state_at(req.world, track, core::cycles_to_ticks(c), req.arm);
    const auto t0 = std::chrono::steady_clock::now();
    if (want[0] && want[1])
      renderer.render_stereo(state, c, frames[0].view(), frames[1].view());
    else
      renderer.render(state, want[0] ? 0 : 1, c, frames[want[0] ? 0 : 1].view());
    // Cycle 0 also draws the static background and warms llvmpipe's shader variants.
    if (c > 0 || req.cycles == 1)
      render_s += std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    for (int i = 0; i < 2; ++i) {
      if (!want[i]) continue;
      const auto& f = frames[static_cast<std::size_t>(i)];
      const cv::Mat grey(f.height(), f.width(), CV_8UC1, const_cast<std::uint8_t*>(f.row(0)),
                         static_cast<std::size_t>(f.stride_bytes()));
      write_frame(req, i, c, grey, videos[static_cast<std::size_t>(i)].get(), pngs);
      ++summary.frames;
    }
    write_truth_row(csv.stream(), c, state);
  }
  for (int i = 0; i < 2; ++i)
    if (videos[static_cast<std::size_t>(i)]) {
      videos[static_cast<std::size_t>(i)]->commit();
      summary.files.push_back(req.out_dir / ("cam" + std::to_string(i) + ".avi"));
    }
  if (!pngs.empty()) {
    summary.files.push_back(pngs.front());
    if (pngs.size() > 1) summary.files.push_back(pngs.back());
  }
  csv.commit();
  summary.files.push_back(csv.target());
  core::write_rig(req.out_dir / "rig.yml", req.rig);
  summary.files.push_back(req.out_dir / "rig.yml");
  const core::StereoFiles stereo = core::stereo_files_beside(req.out_dir / "rig.yml");
  core::write_stereo_files(stereo, req.rig);
  summary.files.insert(summary.files.end(),
                       {stereo.left, stereo.right, stereo.intrinsics, stereo.extrinsics});
  summary.cycles = req.cycles;
  summary.render_us_per_cycle =
      1e6 * render_s / static_cast<double>(req.cycles > 1 ? req.cycles - 1 : 1);
  return summary;
}

}  // namespace trackgrasp::render
