#pragma once
// The scene as data (DESIGN §2): table, oval track, train motion along it, light, and the arm's
// link poses — and the world state at any tick. `render` draws a WorldState; `sim` advances it.
// This module does not know the robot's kinematics: the caller (apps, sim) runs forward
// kinematics in control/ and hands the link poses in (arm_state_from_links).
//
//     const WorldParams params = load_world_params(file);  // or default_world_params()
//     const Track track(params.track);
//     const ArmState arm = arm_state_from_links(params.X_WS, control::puma560_link_poses(q),
//                                               params.gripper_length_m, q, jaw_opening_m);
//     const WorldState w = world_state_at(params, track, t_ticks, arm);
//     // w.train.X_WTrain: where to draw the locomotive; w.arm.X_WL[i]: where to draw link i.
//
// Frames (monogram notation, core/geometry.hpp):
//   W      the world: origin in the plane of the table surface, directly below the robot's
//          axis 1; z up; x from axis 1 towards the track.
//   S      the robot's shoulder (DH base) frame on axis 1; X_WS from the parameters.
//   L0..L6 the PUMA's DH link frames (L0 = S, L6 = T6 = the wrist centre).
//   T      the tool: X_T6T = Tz(gripper_length_m), the point midway between the jaw tips. The
//          jaws close along ±y_T, so x_T is the direction a grasped train's heading takes.
//   K      the track's own frame (internal): centre of the stadium, x_K along the straights.
//   Train  the locomotive's body: origin on the rail top under the train's centre, x along the
//          track tangent in the direction of increasing s, z up. A train running backwards
//          (negative speed) is the same locomotive backing up: it does not turn round, so x
//          still points along +s and the train moves along −x. Heading and tangent therefore
//          never jump at a reversal.
//
// Time is integer ticks (core/ticks.hpp); seconds appear only in the scenario file.
#include <array>
#include <cstdint>
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "trackgrasp/core/geometry.hpp"
#include "trackgrasp/core/ticks.hpp"

namespace trackgrasp::core {
class YamlReader;
}

namespace trackgrasp::world {

using core::Pose;
using core::Vec3;

/// The table: a horizontal rectangle, its surface the plane z = centre_W.z().
/// The default keeps the table's near edge 0.25 m in front of axis 1 so that the robot's
/// pedestal stands beside it, not in it; the table reaches far enough behind and beside the
/// track that cameras looking at the track see textured table everywhere around it.
struct TableParams {
  double size_x_m = 1.3;  // extent in W x and y, centred on `centre_W`
  double size_y_m = 1.6;
  Vec3 centre_W = Vec3(0.9, 0.0, 0.0);  // metres; spans x 0.25…1.55, y −0.8…0.8
  std::uint32_t texture_seed = 7;       // deterministic procedural texture
};

/// What a track is made of (DESIGN §11): a planar curve given by its curvature along arc length.
enum class TrackKind {
  kStadium,   ///< two straights and two half circles (straight_m, radius_m, centre_W, yaws)
  kSegments,  ///< `segments` in order from start_W / start_heading_rad
  kRandom,    ///< a smooth closed track drawn from `random.seed` around centre_W
};

/// One piece of a segments track: over length_m the curvature runs linearly from
/// curvature_1pm to curvature_end_1pm (absent: constant — a circular arc, or at 0 a straight;
/// present: a clothoid). Curvature > 0 turns left (counter-clockwise seen from above), 1/m.
struct TrackSegment {
  double length_m = 0.3;  // (0, 100]
  double curvature_1pm = 0.0;
  std::optional<double> curvature_end_1pm;
};

/// A region of the table plane (W, m): the rectangle x_min..x_max × y_min..y_max and the ring
/// min_radius_m..max_radius_m about (about_x, about_y). The default: the whole plane.
struct PlanarRegion {
  double x_min = -1e9, x_max = 1e9, y_min = -1e9, y_max = 1e9;
  double about_x = 0.0, about_y = 0.0, min_radius_m = 0.0, max_radius_m = 1e9;
  /// Whether (x, y) lies in the region with `margin_m` to spare on every side.
  bool contains(double x, double y, double margin_m = 0.0) const;
};

/// kRandom: a closed track of about length_m whose curvature stays within ±max_curvature_1pm,
/// drawn from seed (the same seed, the same track): an ellipse around centre_W with its long
/// axis as the stadium's (⟂ the line from axis 1, turned by yaw_rad), perturbed by low
/// harmonics; continuous curvature, no self-crossing.
struct RandomTrackParams {
  std::uint64_t seed = 1;
  double length_m = 1.6;           // [0.5, 3]
  double max_curvature_1pm = 8.0;  // [2, 50]
  /// Every point of a drawn track lies in it (a draw that leaves it is redrawn). Not a scenario
  /// key: default_world_params() and load_world_params() set the tool's reach over the table
  /// (tool_reach_region), so a seed gives a track the arm can grasp on; a TrackParams built by
  /// hand keeps the whole plane unless it sets one.
  PlanarRegion region;
};

/// The track: `kind` picks which of the keys below make it. Every kind lies in the horizontal
/// plane at the rail-top height (stadium and random: centre_W.z(); segments: start_W.z()).
///
/// kStadium: two straights joined by two half circles. Arc length s = 0 is the start of the
/// first straight; s grows counter-clockwise seen from above, so the curvature on the bends is
/// +1/radius. In the track frame K the first straight runs from (−straight/2, −radius) to
/// (+straight/2, −radius). The long axis (x_K) points at yaw long_axis_yaw0_rad + yaw_rad in W:
/// yaw0 = 90° puts it perpendicular to the line from axis 1 (W x), as PUMA560.md requires for
/// reach; yaw_rad is the paper's "slightly rotated in the plane".
/// kSegments: from start_W heading start_heading_rad, the segments in order. closed: the end
/// must meet the start (position within 1 mm, heading within 0.1°, mod 2π); a level crossing
/// (a figure-eight) is allowed. Open (closed false): the train stops at the end.
struct TrackParams {
  TrackKind kind = TrackKind::kStadium;
  double straight_m = 0.30;
  double radius_m = 0.15;  // 0.6 m x 0.3 m overall
  // Centre 0.58 m from axis 1 (PUMA560.md: centres 0.52–0.66 m are reachable, 0.57–0.60 m
  // recommended); z = rail top, 0.01 m above the table and 0.30 m below the shoulder.
  Vec3 centre_W = Vec3(0.58, 0.0, 0.01);
  double yaw_rad = 0.17453292519943295;            // 10°
  double long_axis_yaw0_rad = 1.5707963267948966;  // 90°: long axis ⟂ the line from the robot
  bool closed = true;                              // kSegments (stadium and random are closed)
  Vec3 start_W = Vec3(0.58, -0.15, 0.01);          // kSegments: the point at s = 0 (rail top)
  double start_heading_rad = 1.7453292519943295;   // kSegments: travel direction at s = 0
  std::vector<TrackSegment> segments;              // kSegments
  RandomTrackParams random;                        // kRandom
};

struct TrackPoint {
  Vec3 p_W;              // on the track centre line, rail-top height
  double heading_rad;    // direction of increasing s in the table plane, atan2 in W, in [−π, π]
  double curvature_1pm;  // signed: > 0 turning left (the stadium's bends: +1/radius)
};

/// An arc-length parameterised track of any kind. Immutable; at() allocates nothing.
class Track {
 public:
  /// Throws core::Error("world.track", field, …): a bad value, a closed segments track that
  /// does not close (naming how far it misses), a random draw that cannot meet its curvature.
  explicit Track(const TrackParams& params);
  double length_m() const { return length_m_; }
  bool closed() const { return closed_; }
  /// The point at arc length s: closed, any finite s (wraps modulo the length); open, s is
  /// clamped into [0, length]. Throws core::Error for a non-finite s rather than giving NaN.
  TrackPoint at(double s_m) const;
  /// Closed: s wrapped into [0, length); open: clamped into [0, length].
  double wrap(double s_m) const;
  /// The rail-top height of the track's plane (W z).
  double rail_top_z_m() const { return z_m_; }
  const TrackParams& params() const { return params_; }

 private:
  /// A piece with curvature k0 + dk·u over u ∈ [0, len), starting at (x0, y0) heading th0.
  struct Piece {
    double s0, len, x0, y0, th0, k0, dk;
  };
  TrackPoint stadium_at(double s) const;
  TrackPoint piece_at(double s) const;
  void build_segments();  // kSegments: the pieces integrated from start_W in order
  void build_random();    // kRandom: the pieces between samples of the drawn curve

  TrackParams params_;
  double length_m_ = 0.0;
  bool closed_ = true;
  double z_m_ = 0.0;
  double cos_yaw_ = 1.0, sin_yaw_ = 0.0;  // stadium: R_WK, the long axis' direction in W
  std::vector<Piece> pieces_;             // segments and random
};

/// Train speed over time: knots (t, v) joined linearly (ramps), held before the first and after
/// the last knot. A negative speed runs backwards (a reversal is a ramp through zero, or a
/// step when two knots are one tick apart). Knot times must increase strictly.
///
/// distance_at(t) = ∫_0^t v dt is exact for this piecewise-linear v: a sum of trapezoids whose
/// widths are integer tick differences — no floating-point time is accumulated, and the result
/// depends only on the knots and t (the same query always gives the same bits).
struct SpeedKnot {
  core::Ticks t = 0;
  double v_mps = 0.2;
};
struct SpeedProfile {
  std::vector<SpeedKnot> knots = {SpeedKnot{0, 0.2}};
  /// v(t); 0 when there are no knots. Throws core::Error when the knot times do not increase.
  double speed_at(core::Ticks t) const;
  /// ∫_0^t v dt (metres); s(0) = 0, negative t integrates backwards. 0 when there are no knots.
  /// O(number of knots). Throws core::Error when the knot times do not increase.
  double distance_at(core::Ticks t) const;
};

struct TrainParams {
  double length_m = 0.18;
  double width_m = 0.05;
  double height_m = 0.06;
  double s0_m = 0.0;  // arc length at t = 0
  SpeedProfile speed;
  std::uint32_t texture_seed = 3;  // visible detail everywhere
};

struct LightParams {
  Vec3 p_W = Vec3(0.2, -0.6, 2.0);  // a point light (metres); shadows are projected onto the table
  double ambient = 0.35;            // fractions of full brightness, each in [0, 1]
  double diffuse = 0.65;
};

/// The arm as the caller computed it (forward kinematics lives in control/). Build it with
/// arm_state_from_links(); a default-constructed ArmState has every frame at the W origin.
struct ArmState {
  std::array<double, 6> q = {0, 0, 0, 0, 0, 0};  // joint angles, rad
  double jaw_opening_m = 0.09;                   // distance between the jaws' inner faces
  std::array<Pose, 7> X_WL = {Pose::Identity(), Pose::Identity(), Pose::Identity(),
                              Pose::Identity(), Pose::Identity(), Pose::Identity(),
                              Pose::Identity()};  // link frames 0..6 in W (0 = S, 6 = T6)
  Pose X_WT = Pose::Identity();                   // tool (gripper centre between the jaw tips)
};

/// X_WL[i] = X_WS · X_SL[i] and X_WT = X_WL[6] · Tz(gripper_length_m). The caller passes the
/// forward kinematics: arm_state_from_links(p.X_WS, control::puma560_link_poses(q), ...), which
/// keeps world/ (and render/, which draws it) free of control/ (DESIGN §2).
ArmState arm_state_from_links(const Pose& X_WS, const std::array<Pose, 7>& X_SL,
                              double gripper_length_m, const std::array<double, 6>& q,
                              double jaw_opening_m);

struct WorldParams {
  TableParams table;
  TrackParams track;
  TrainParams train;
  LightParams light;
  // Shoulder 0.31 m above the table: the rail top (0.01 m) is then 0.30 m below it, which
  // with the 0.15 m gripper pointing down puts the wrist centre 0.10–0.15 m below the shoulder
  // (PUMA560.md, "Where to put the track"). No rotation: with q1 = 0 the arm points along W x,
  // at the track. The pedestal's foot (0.672 m below the shoulder) is then at z = −0.362:
  // the robot stands on a floor 0.362 m below the table top, beside the table.
  Pose X_WS = core::make_pose(core::Mat3::Identity(), Vec3(0.0, 0.0, 0.31));
  double gripper_length_m = 0.15;  // T6 origin to the jaw tips (X_T6T = Tz(length))
};

struct TrainState {
  double s_m = 0.0;          // arc length of the train's centre: closed, wrapped into [0, length);
                             // open, clamped into [0, length]
  double travelled_m = 0.0;  // signed distance run since t = 0 (not wrapped): s0 + this = s
  double speed_mps = 0.0;    // along +s; negative when backing up; 0 stopped at an open end
  bool at_end = false;       // an open path: the train has run into one of its ends and stopped
  TrackPoint track_point;    // the track at s_m
  Pose X_WTrain = Pose::Identity();
};

/// The Train frame at rail-top point p_W facing heading_rad (about W z; world.hpp, frame Train).
Pose train_pose(const Vec3& p_W, double heading_rad);

struct WorldState {
  core::Ticks t = 0;
  TrainState train;
  ArmState arm;
};

/// The defaults above (the values scenarios/default.yaml spells out), the random track's region
/// set to tool_reach_region of them.
WorldParams default_world_params();

/// Where the loop's tool reaches with the jaws down (the targets' workspace of its trajectory
/// generator, sim/src/arm_start.cpp trajectory_params_for): over p's table and
/// kToolReachMinM..kToolReachMaxM (world/arm_geometry.hpp) from axis 1 (X_WS's origin).
PlanarRegion tool_reach_region(const WorldParams& p);

/// The world at tick t, with the arm as given. `track` must be Track(params.track); the
/// caller keeps it to avoid rebuilding it each tick.
WorldState world_state_at(const WorldParams& params, const Track& track, core::Ticks t,
                          const ArmState& arm);
/// The same, building the track from params.track.
WorldState world_state_at(const WorldParams& params, core::Ticks t, const ArmState& arm);

/// Reads the `world:` section of a scenario YAML file. Every field is optional and defaults to
/// the values above; other top-level sections (cameras:, render:, …) are left to their readers.
/// Throws core::Error(file, dotted key, what was expected) on a malformed field — wrong type,
/// non-finite number, out-of-range value, non-increasing knot times, an unknown key — and
/// core::Error(file, "", ...) when the file is missing or is not valid YAML. Knot times are
/// written in seconds (`t_s`) and rounded to the nearest tick.
/// Schema: scenarios/default.yaml.
WorldParams load_world_params(const std::filesystem::path& scenario_file);
/// The same from a reader (a document in memory: core::YamlReader's second constructor).
WorldParams load_world_params(const core::YamlReader& reader);

/// Only the `world.track` section of a scenario file (every other key and section is ignored,
/// not even checked, except world.X_WS and world.table, which place a random track's region):
/// for tools that need a scenario's path and nothing else
/// (`trackgrasp filter-eval --track FILE`). Absent keys under it default as in TrackParams.
/// Throws core::Error(file, "world.track…", what was expected) as load_world_params does, and
/// also when the file has no world.track (or has it twice).
TrackParams load_track_params(const std::filesystem::path& scenario_file);

/// The `world:` section for `params` as YAML text ("world:\n  ..."), every field written, in
/// the layout load_world_params reads back: doubles in shortest round-trip form, X_WS as a
/// position and roll-pitch-yaw (read back to about 1e-15). For recording the scenario a run used.
std::string world_params_to_yaml(const WorldParams& params);

}  // namespace trackgrasp::world
