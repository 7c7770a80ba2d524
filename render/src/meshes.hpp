#pragma once
// Triangle meshes of the scene (private): primitives, and the builders for the table, the track,
// the locomotive, the arm with its gripper and the markers. Everything is plain data (no GL).
//
// A vertex carries its position and normal in the mesh's frame, a texture coordinate in METRES
// (the draw call scales it by 1 / the texture's period), and an albedo in [0, 1].
// Winding: every triangle is counter-clockwise seen from the side its normal points to (from
// outside a solid), so that the renderer can cull back faces.
#include <array>
#include <cstdint>
#include <span>
#include <vector>

#include "trackgrasp/core/geometry.hpp"
#include "trackgrasp/render/renderer.hpp"
#include "trackgrasp/world/arm_geometry.hpp"
#include "trackgrasp/world/world.hpp"

namespace trackgrasp::render::detail {

struct Vertex {
  float p[3];
  float n[3];
  float uv[2];
  float albedo;
};
static_assert(sizeof(Vertex) == 9 * sizeof(float));

class MeshBuilder {
 public:
  std::vector<Vertex>& vertices() { return v_; }
  const std::vector<Vertex>& vertices() const { return v_; }
  std::size_t size() const { return v_.size(); }

  /// Faces of a box, by the local axis they face along: kMinusZ is the bottom.
  enum Face : unsigned {
    kMinusX = 1,
    kPlusX = 2,
    kMinusY = 4,
    kPlusY = 8,
    kMinusZ = 16,
    kPlusZ = 32
  };
  static constexpr unsigned kAllFaces = 63;
  static constexpr unsigned kNoBottom = kAllFaces & ~kMinusZ;

  /// An axis-aligned box [lo, hi] of the local frame, placed by X (local → mesh frame), with
  /// the faces in `faces` (a face nobody can see costs llvmpipe as much as one they can). The
  /// texture coordinate of a face is its two in-plane mesh-frame coordinates.
  void box(const core::Pose& X, const core::Vec3& lo, const core::Vec3& hi, double albedo,
           unsigned faces = kNoBottom);
  /// A cylinder about the local z axis, radius r, from z0 to z1; caps at z0 / z1 on request.
  void cylinder(const core::Pose& X, double r, double z0, double z1, int segments, double albedo,
                bool cap0 = true, bool cap1 = true);
  /// A cylinder from a to b (mesh frame) without caps; nothing when |b − a| is below 1e-6 m.
  void cylinder_between(const core::Vec3& a, const core::Vec3& b, double r, int segments,
                        double albedo);
  /// A UV sphere (rings x segments, segments even): centrally symmetric, so its silhouette's
  /// centroid is the projection of its centre (up to perspective's second-order term).
  void sphere(const core::Vec3& c, double r, int rings, int segments, double albedo);
  /// A quad a b c d, which must be counter-clockwise seen from the side `n` points to.
  void quad(const core::Vec3& a, const core::Vec3& b, const core::Vec3& c, const core::Vec3& d,
            const core::Vec3& n, double albedo, const core::Vec2& uva, const core::Vec2& uvb,
            const core::Vec2& uvc, const core::Vec2& uvd);

 private:
  void vertex(const core::Vec3& p, const core::Vec3& n, const core::Vec2& uv, double albedo);
  std::vector<Vertex> v_;
};

/// The floor a pedestal's length below the shoulder, the table top with its edges.
void build_floor(MeshBuilder& m, const world::WorldParams& w);
void build_table(MeshBuilder& m, const world::WorldParams& w);
/// Ties and two rails along world::Track (rail top at track.centre_W.z()): the rails as
/// continuous strips (top and both sides) sampled every 3 cm on the bends.
void build_track(MeshBuilder& m, const world::WorldParams& w, MeshBuilder& rails);
/// The locomotive in its own frame (world.hpp, frame Train), sized by TrainParams: frame,
/// wheels, boiler with bands, smokebox, chimney, dome, cab with windows and roof, stripes.
void build_train(MeshBuilder& m, const world::TrainParams& p);
/// The PUMA 560 drawn from its DH link frames in W: pedestal, a cylinder along each link's
/// d (along z_{i−1}) and a (along x_i) offsets, a drum on each joint axis. `segments` sets
/// the cylinders' roundness (the shadow pass uses a coarser arm).
/// With `link_ends`, (*link_ends)[i] := m.size() after the pedestal (i = 0) and after link i.
void build_arm(MeshBuilder& m, const world::ArmState& arm, int segments = 8,
               std::array<std::size_t, 7>* link_ends = nullptr);
/// A coarse stand-in for the locomotive's shadow: its frame, boiler and cab as boxes.
void build_train_shadow_proxy(MeshBuilder& m, const world::TrainParams& p);
/// The parallel-jaw gripper in W: flange from T6, palm, and two fingers whose inner faces lie
/// at ±jaw_opening/2 along y_T, from z_T = −kFingerLengthM to 0 (the tips at the tool point).
void build_gripper(MeshBuilder& m, const world::ArmState& arm);
void build_markers(MeshBuilder& m, std::span<const Marker> markers);
/// The chessboard in its own frame B (renderer.hpp, Chessboard; X_WB is not used): the front
/// (normal −z_B, 6 vertices) as one quad over the pattern and its one-square margin, texture
/// coordinates 0..1 across it (chessboard_texels), then the back (+z_B) as one mid-grey quad.
void build_chessboard(MeshBuilder& m, const Chessboard& board);
/// The front's texture: (cols + 3) x (rows + 3) squares of kChessboardTexelsPerSquare texels
/// (row 0 at the board's −y edge), dark and light greys; its size in width x height.
std::vector<std::uint8_t> chessboard_texels(const Chessboard& board, int& width, int& height);
inline constexpr int kChessboardTexelsPerSquare = 16;

// The arm's and gripper's shape: world data (world/arm_geometry.hpp).
using world::kFingerLengthM;
using world::kFingerThicknessM;
using world::kFingerWidthM;
using world::kPedestalHeightM;

}  // namespace trackgrasp::render::detail
