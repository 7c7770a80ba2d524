#pragma once
// The host's own synthetic scene for the bias calibration (host.hpp, SyntheticScene): the train
// as the host knows it — a box of the object's declared size standing on the rail top, facing
// the way it moves — drawn through the host's calibrated cameras onto a plain table and run
// through a PIPE of the same program and latency. Everything in it is what DESIGN §10 allows:
// the rig as calibrated (lens distortion included), the object's size, the PIPE's own program.
// Nothing in it is the scene's appearance: the box's faces have fixed greys of our choosing
// (TrainModelSceneParams), the table is uniform, there is no light, shadow, texture, sensor
// noise or renderer — so it is not an oracle (docs/host.md, "The honest bias model").
//
//     TrainModelScene scene(model_params);       // rig, box, PIPE program
//     Host host(params, &scene);                 // params.bias_synthesis = true
//
// What it models: where in each image the PIPE's motion-energy centroid of a moving box lies
// against the projection of the box's reference point — the visible faces (the side a camera
// looks at from above pulls its centroid towards it), the temporal pair's displacement and
// the latency. What it cannot: the real object's shape and texture, its shadow.
//
// Drawing: each face the camera sees (a convex box's visible faces tile its silhouette without
// overlap) is a quadrilateral between its projected corners; a pixel's grey is the mean over
// samples_per_axis² sample points of the face grey covering each (the table's elsewhere), so
// a sub-pixel move changes the grey at the edges as a camera's pixel would. Only the rectangle
// the box covered last cycle and covers now is redrawn.
//
// Timing: one cycle() per vision cycle (consecutive multiples of kTicksPerCycle); the readout
// is the one whose I0 was captured latency_cycles earlier (pipe_emu/emulator.hpp), nullopt
// while the PIPE fills. Allocation: sized in the constructor; cycle() allocates nothing.
#include <array>
#include <memory>
#include <optional>

#include "trackgrasp/core/camera.hpp"
#include "trackgrasp/core/image.hpp"
#include "trackgrasp/host/host.hpp"
#include "trackgrasp/pipe_emu/params.hpp"

namespace trackgrasp::pipe_emu {
class PipeEmulator;
}

namespace trackgrasp::host {

struct TrainModelSceneParams {
  core::StereoRig rig;  // the host's own cameras, as calibrated
  /// The object's declared size (m): length along its heading, width, height above the rail
  /// top; the reference point is the bottom face's centre.
  double length_m = 0.18, width_m = 0.05, height_m = 0.06;
  pipe_emu::PipeParams pipe;  // the PIPE program of the real cameras
  int min_pixels = 6;         // a centroid from fewer moving pixels is "no motion found"
  /// Face greys (0..255): the top, the sides (along the heading) and the ends, and the table.
  /// Chosen, not known: contrast for the PIPE's gradients, nothing of the real scene.
  int top_grey = 200, side_grey = 140, end_grey = 170, table_grey = 70;
  /// Surface detail (texture_cell_m > 0): each face in square cells of this side (m), each
  /// cell's grey the face's ± a fixed pseudo-random offset up to texture_contrast (0..127).
  /// Not the object's texture (the host does not know it): that it has some, so that motion
  /// energy comes from its whole visible surface, not only its outline. 0: plain faces.
  double texture_cell_m = 0.006;
  int texture_contrast = 60;
  int samples_per_axis = 4;  // coverage samples per pixel and axis, 1..16
  /// Throws core::Error("host", "bias_model." + field, expected).
  void validate() const;
};

class TrainModelScene : public SyntheticScene {
 public:
  explicit TrainModelScene(const TrainModelSceneParams& params);
  ~TrainModelScene() override;
  TrainModelScene(const TrainModelScene&) = delete;
  TrainModelScene& operator=(const TrainModelScene&) = delete;

  /// `window` is not used: nothing but the box moves in this scene.
  std::optional<Readout> cycle(core::Ticks t, const core::Vec3& put_W, double heading_rad,
                               const TrainPrediction& window) override;

 private:
  /// A pixel rectangle [x0, x1) x [y0, y1), clipped to the image.
  struct PixelRect {
    int x0 = 0, y0 = 0, x1 = 0, y1 = 0;
  };
  /// Draws the box at put_W, heading_rad into camera c's frame; returns the rectangle it covers.
  PixelRect draw_box(int c, const core::Vec3& put_W, double heading_rad);
  void fill(int c, const PixelRect& r, int grey);

  TrainModelSceneParams p_;
  std::unique_ptr<pipe_emu::PipeEmulator> pipe_;
  std::array<core::Plane<std::uint8_t>, 2> frames_;
  std::array<PixelRect, 2> drawn_{};
  core::Ticks first_tick_ = 0;
  bool started_ = false;
};

}  // namespace trackgrasp::host
