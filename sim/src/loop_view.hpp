#pragma once
// Private to sim/: the loop seen through the two cameras — `trackgrasp sim --video` (both views
// side by side with the centroids, the host's prediction, the set point and the schema state
// drawn on them, one frame per vision cycle) and `--view` (the same in an OpenCV highgui window
// with an XY plot of the track, the set points, the tool and the measurements, refreshed every
// 500 ms of sim time as the paper's Fig. 18 was in X windows; works under Xvfb).
// In the model mode the frames are rendered here; the render mode hands in its own.
#include <array>
#include <deque>
#include <filesystem>
#include <memory>
#include <optional>
#include <string>

#include "trackgrasp/core/image.hpp"
#include "trackgrasp/host/host.hpp"
#include "trackgrasp/render/atomic_video.hpp"
#include "trackgrasp/render/renderer.hpp"
#include "trackgrasp/sim/arm_run.hpp"

namespace trackgrasp::sim::detail {

class LoopView {
 public:
  /// Throws core::Error("--view", ...) without a display, ("--video", ...) without a writer.
  LoopView(const ArmRunConfig& config, const world::Track& track, const core::StereoRig& rig);
  ~LoopView();
  /// One vision cycle: `w` is the world now (arm included); `frames` the cameras' images when
  /// the caller has them (render mode), else they are rendered here.
  void cycle(core::Ticks t, const world::WorldState& w, const host::HostCycleLog* host,
             const std::string& state, const core::Vec3& setpoint_W,
             const std::array<core::ConstImageView<std::uint8_t>, 2>* frames);
  /// Closes the window and moves the video into place.
  void finish();
  /// Both cameras' images of the last cycle() (valid until the next one; the MCAP recording's).
  const std::array<core::ConstImageView<std::uint8_t>, 2>& frames() const { return frames_; }

 private:
  void draw_xy();
  /// snapshot_dir: the views as snapshot_NN_STATE.png when `state` is new.
  void snapshot(const std::string& state);
  const ArmRunConfig& c_;
  const world::Track& track_;
  const core::StereoRig& rig_;
  std::unique_ptr<render::Renderer> renderer_;
  std::array<core::Plane<std::uint8_t>, 2> own_;
  std::array<core::ConstImageView<std::uint8_t>, 2> frames_{};
  std::unique_ptr<render::AtomicVideo> video_;
  bool window_ = false;
  struct Trail {
    core::Vec3 train, tool, setpoint;
    std::optional<core::Vec3> measured;
  };
  std::deque<Trail> trail_;
  std::uint64_t cycles_ = 0;
  std::string last_state_;  // snapshot_dir: the state of the last snapshot
  int snapshots_ = 0;
  struct Canvas;
  std::unique_ptr<Canvas> canvas_;
};

}  // namespace trackgrasp::sim::detail
