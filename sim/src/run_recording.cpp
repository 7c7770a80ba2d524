// The run as an MCAP recording (run_recording.hpp).
#include "run_recording.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <functional>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <string_view>

#include "arm_loop.hpp"
#include "arm_solids.hpp"
#include "json_text.hpp"
#include "trackgrasp/core/build_info.hpp"
#include "trackgrasp/core/error.hpp"
#include "trackgrasp/core/mcap_writer.hpp"
#include "trackgrasp/sim/scenario.hpp"

namespace trackgrasp::sim::detail {

using core::Pose;
using core::Vec3;

std::uint64_t ticks_to_ns(core::Ticks t) {
  constexpr std::int64_t kNsPerS = 1'000'000'000, tps = core::kTicksPerSecond;
  const std::int64_t whole = t / tps, rest = t % tps;  // rest · 1e9 < 6e15: no overflow
  return static_cast<std::uint64_t>(whole * kNsPerS + (rest * kNsPerS + tps / 2) / tps);
}

namespace {

using J = nlohmann::ordered_json;

// ---- JSON Schema texts (Foxglove's field names and types; descriptions ours) ----------------

J typed(const char* type, const char* description = nullptr) {
  J j = {{"type", type}};
  if (description) j["description"] = description;
  return j;
}
J object(const char* title, J properties) {
  return {{"title", title}, {"type", "object"}, {"properties", std::move(properties)}};
}
J array_of(J items) { return {{"type", "array"}, {"items", std::move(items)}}; }
J time_schema() {
  return object("time", {{"sec", {{"type", "integer"}, {"minimum", 0}}},
                         {"nsec", {{"type", "integer"}, {"minimum", 0}, {"maximum", 999999999}}}});
}
J xyz_schema(const char* title) {
  return object(title, {{"x", typed("number")}, {"y", typed("number")}, {"z", typed("number")}});
}
J quaternion_schema() {
  return object("foxglove.Quaternion", {{"x", typed("number")},
                                        {"y", typed("number")},
                                        {"z", typed("number")},
                                        {"w", typed("number")}});
}
J pose_schema() {
  return object("foxglove.Pose", {{"position", xyz_schema("foxglove.Vector3")},
                                  {"orientation", quaternion_schema()}});
}
J color_schema() {
  return object("foxglove.Color", {{"r", typed("number")},
                                   {"g", typed("number")},
                                   {"b", typed("number")},
                                   {"a", typed("number")}});
}
J point2_schema() {
  return object("foxglove.Point2", {{"x", typed("number")}, {"y", typed("number")}});
}

std::string raw_image_schema() {
  J data = typed("string", "pixels, row by row (step bytes a row), base64");
  data["contentEncoding"] = "base64";
  return object("foxglove.RawImage",
                {{"timestamp", time_schema()},
                 {"frame_id", typed("string", "the camera's optical frame (x right, y down)")},
                 {"width", typed("integer")},
                 {"height", typed("integer")},
                 {"encoding", typed("string", "mono8: one byte a pixel")},
                 {"step", typed("integer", "bytes a row")},
                 {"data", data}})
      .dump();
}

std::string camera_calibration_schema() {
  const J numbers = array_of(typed("number"));
  return object("foxglove.CameraCalibration",
                {{"timestamp", time_schema()},
                 {"frame_id", typed("string")},
                 {"width", typed("integer")},
                 {"height", typed("integer")},
                 {"distortion_model", typed("string", "plumb_bob: D = k1 k2 p1 p2 k3 (OpenCV's)")},
                 {"D", numbers},
                 {"K", numbers},
                 {"R", numbers},
                 {"P", numbers}})
      .dump();
}

std::string image_annotations_schema() {
  const J circle = object("foxglove.CircleAnnotation", {{"timestamp", time_schema()},
                                                        {"position", point2_schema()},
                                                        {"diameter", typed("number")},
                                                        {"thickness", typed("number")},
                                                        {"fill_color", color_schema()},
                                                        {"outline_color", color_schema()}});
  const J points = object(
      "foxglove.PointsAnnotation",
      {{"timestamp", time_schema()},
       {"type", typed("integer", "0 unknown, 1 points, 2 line loop, 3 line strip, 4 line list")},
       {"points", array_of(point2_schema())},
       {"outline_color", color_schema()},
       {"outline_colors", array_of(color_schema())},
       {"fill_color", color_schema()},
       {"thickness", typed("number")}});
  const J text = object("foxglove.TextAnnotation", {{"timestamp", time_schema()},
                                                    {"position", point2_schema()},
                                                    {"text", typed("string")},
                                                    {"font_size", typed("number")},
                                                    {"text_color", color_schema()},
                                                    {"background_color", color_schema()}});
  return object("foxglove.ImageAnnotations", {{"circles", array_of(circle)},
                                              {"points", array_of(points)},
                                              {"texts", array_of(text)}})
      .dump();
}

std::string scene_update_schema() {
  const auto primitive = [](const char* title, J extra) {
    J p = {{"pose", pose_schema()}, {"size", xyz_schema("foxglove.Vector3")}};
    for (auto& [k, v] : extra.items()) p[k] = v;
    p["color"] = color_schema();
    return object(title, std::move(p));
  };
  const J line = object("foxglove.LinePrimitive",
                        {{"type", typed("integer", "0 line strip, 1 line loop, 2 line list")},
                         {"pose", pose_schema()},
                         {"thickness", typed("number")},
                         {"scale_invariant", typed("boolean")},
                         {"points", array_of(xyz_schema("foxglove.Point3"))},
                         {"color", color_schema()},
                         {"colors", array_of(color_schema())},
                         {"indices", array_of(typed("integer"))}});
  const J entity = object(
      "foxglove.SceneEntity",
      {{"timestamp", time_schema()},
       {"frame_id", typed("string")},
       {"id", typed("string")},
       {"lifetime", object("duration", {{"sec", typed("integer")}, {"nsec", typed("integer")}})},
       {"frame_locked", typed("boolean")},
       {"metadata", array_of(object("foxglove.KeyValuePair",
                                    {{"key", typed("string")}, {"value", typed("string")}}))},
       {"cubes", array_of(primitive("foxglove.CubePrimitive", J::object()))},
       {"spheres", array_of(primitive("foxglove.SpherePrimitive", J::object()))},
       {"cylinders",
        array_of(primitive("foxglove.CylinderPrimitive",
                           {{"bottom_scale", typed("number")}, {"top_scale", typed("number")}}))},
       {"lines", array_of(line)}});
  const J deletion =
      object("foxglove.SceneEntityDeletion", {{"timestamp", time_schema()},
                                              {"type", typed("integer", "0 matching id, 1 all")},
                                              {"id", typed("string")}});
  return object("foxglove.SceneUpdate",
                {{"deletions", array_of(deletion)}, {"entities", array_of(entity)}})
      .dump();
}

std::string frame_transform_schema() {
  return object("foxglove.FrameTransform", {{"timestamp", time_schema()},
                                            {"parent_frame_id", typed("string")},
                                            {"child_frame_id", typed("string")},
                                            {"translation", xyz_schema("foxglove.Vector3")},
                                            {"rotation", quaternion_schema()}})
      .dump();
}

// ---- the key series: one table makes both the schema and the message ------------------------

/// What a series value may need beyond the row.
struct SeriesInputs {
  const ArmRow& row;
  std::optional<double> host_prediction_error_mm;  // the packet against the truth at its instant
};
struct SeriesField {
  std::string name;
  const char* description;
  std::function<std::optional<double>(const SeriesInputs&)> value;  // none: null (no value)
};
std::optional<double> if_valid(bool valid, double v) {
  return valid ? std::optional<double>(v) : std::nullopt;
}
std::vector<SeriesField> series_fields() {
  std::vector<SeriesField> f = {
      {"t_s", "simulated time, s", [](const SeriesInputs& s) { return s.row.t_s; }},
      {"residual_m", "the trajectory generator's residual, m",
       [](const SeriesInputs& s) { return s.row.residual_m; }},
      {"cross_mm", "actual tool − true grasp point across the train, mm",
       [](const SeriesInputs& s) { return s.row.cross_mm; }},
      {"along_mm", "… along the train, mm", [](const SeriesInputs& s) { return s.row.along_mm; }},
      {"vertical_mm", "… vertical, mm", [](const SeriesInputs& s) { return s.row.vertical_mm; }},
      {"jaw_error_deg", "tool x against the train's tangent (mod 180°), deg",
       [](const SeriesInputs& s) { return s.row.jaw_error_deg; }},
      {"cmd_jaw_error_deg", "the commanded tool's x against it, deg",
       [](const SeriesInputs& s) { return s.row.cmd_jaw_error_deg; }},
      {"jaw_opening_m", "between the jaws' inner faces, m",
       [](const SeriesInputs& s) { return s.row.jaw_opening_m; }},
      {"host_prediction_error_mm",
       "the host's packet (capture + horizon) against the truth at that instant, XY, mm; null: "
       "no packet",
       [](const SeriesInputs& s) { return s.host_prediction_error_mm; }},
      {"host_heading_error_deg", "the packet's heading against the train's axis, deg; null: none",
       [](const SeriesInputs& s) { return if_valid(s.row.sent, s.row.host_heading_error_deg); }},
      {"estimate_error_mm", "the filter's state at capture against the truth then, XY, mm",
       [](const SeriesInputs& s) {
         const Vec3 e = s.row.estimate_W - s.row.truth_at_capture_W;
         return if_valid(s.row.estimate_valid, 1e3 * std::hypot(e.x(), e.y()));
       }},
      {"ray_gap_mm", "the triangulation's ray gap, mm; null: none",
       [](const SeriesInputs& s) { return if_valid(s.row.ray_gap_m >= 0, 1e3 * s.row.ray_gap_m); }},
      {"measured", "1: both centroids read out and triangulated",
       [](const SeriesInputs& s) { return s.row.measured ? 1.0 : 0.0; }},
      {"sent", "1: the host sent a packet",
       [](const SeriesInputs& s) { return s.row.sent ? 1.0 : 0.0; }},
  };
  // (Names from tables: GCC 12 reports a false -Wrestrict on "literal" + std::string.)
  static constexpr const char* kUv[4] = {"u0_px", "v0_px", "u1_px", "v1_px"};
  for (std::size_t i = 0; i < 4; ++i)
    f.push_back(
        {kUv[i], "the centroid read out this cycle (captured a latency ago), px; null: none",
         [i](const SeriesInputs& s) { return if_valid(s.row.uv_px[i] >= 0, s.row.uv_px[i]); }});
  static constexpr const char* kSetpoint[3] = {"setpoint_x_m", "setpoint_y_m", "setpoint_z_m"};
  for (int k = 0; k < 3; ++k)
    f.push_back({kSetpoint[k], "the set point (the commanded tool point) in W, m",
                 [k](const SeriesInputs& s) { return s.row.commanded_tool_W[k]; }});
  static constexpr const char* kQ[6][2] = {{"q1_rad", "q1_cmd_rad"}, {"q2_rad", "q2_cmd_rad"},
                                           {"q3_rad", "q3_cmd_rad"}, {"q4_rad", "q4_cmd_rad"},
                                           {"q5_rad", "q5_cmd_rad"}, {"q6_rad", "q6_cmd_rad"}};
  for (std::size_t i = 0; i < 6; ++i) {
    f.push_back({kQ[i][0], "joint angle (the servos'), rad",
                 [i](const SeriesInputs& s) { return s.row.q_actual[i]; }});
    f.push_back({kQ[i][1], "joint angle commanded (before rate limiting), rad",
                 [i](const SeriesInputs& s) { return s.row.q_commanded[i]; }});
  }
  return f;
}

std::string series_schema(const std::vector<SeriesField>& fields) {
  J props = {{"timestamp", time_schema()}};
  for (const SeriesField& f : fields)
    props[f.name] = {{"type", {"number", "null"}}, {"description", f.description}};
  return object("trackgrasp.Series", std::move(props)).dump();
}

// ---- message text --------------------------------------------------------------------------

struct Rgba {
  double r, g, b, a;
};
constexpr Rgba kTable{0.72, 0.66, 0.55, 1.0}, kTrack{0.25, 0.25, 0.25, 1.0};
constexpr Rgba kTrain{0.80, 0.16, 0.10, 1.0}, kArm{0.82, 0.83, 0.88, 1.0};
constexpr Rgba kGripper{0.30, 0.30, 0.36, 1.0}, kPrediction{1.0, 0.0, 0.0, 1.0};
constexpr Rgba kSetpoint{1.0, 0.86, 0.0, 1.0}, kCentroid{0.0, 0.86, 0.0, 1.0};
constexpr Rgba kTruth{1.0, 1.0, 1.0, 1.0}, kLabel{0.0, 1.0, 1.0, 1.0};
constexpr Rgba kNone{0.0, 0.0, 0.0, 0.0}, kLabelBack{0.0, 0.0, 0.0, 0.5};

void put_time(JsonText& j, std::uint64_t ns) {
  j.key("timestamp").open('{');
  j.key("sec").integer(static_cast<std::int64_t>(ns / 1'000'000'000u));
  j.key("nsec").integer(static_cast<std::int64_t>(ns % 1'000'000'000u)).close('}');
}
void put_xyz(JsonText& j, const char* key, const Vec3& v) {
  j.key(key).open('{').key("x").num(v.x()).key("y").num(v.y()).key("z").num(v.z()).close('}');
}
void put_quaternion(JsonText& j, const char* key, const core::Mat3& R) {
  const Eigen::Quaterniond q(R);
  j.key(key).open('{').key("x").num(q.x()).key("y").num(q.y()).key("z").num(q.z());
  j.key("w").num(q.w()).close('}');
}
void put_pose(JsonText& j, const Pose& X) {
  j.key("pose").open('{');
  put_xyz(j, "position", X.translation());
  put_quaternion(j, "orientation", X.linear());
  j.close('}');
}
void put_color(JsonText& j, const char* key, const Rgba& c) {
  j.key(key).open('{').key("r").num(c.r).key("g").num(c.g).key("b").num(c.b).key("a").num(c.a);
  j.close('}');
}
/// A SceneEntity's opening fields; the caller adds its primitives and closes it.
void open_entity(JsonText& j, std::uint64_t ns, std::string_view frame, std::string_view id) {
  j.open('{');
  put_time(j, ns);
  j.key("frame_id").str(frame).key("id").str(id);
  j.key("lifetime").open('{').key("sec").integer(0).key("nsec").integer(0).close('}');
  j.key("frame_locked").boolean(true).key("metadata").open('[').close(']');
}
/// A cube, sphere or cylinder primitive (size: edge lengths, or diameters and height).
void put_solid(JsonText& j, const Pose& X, const Vec3& size, const Rgba& color, bool cylinder) {
  j.open('{');
  put_pose(j, X);
  put_xyz(j, "size", size);
  if (cylinder) j.key("bottom_scale").num(1.0).key("top_scale").num(1.0);
  put_color(j, "color", color);
  j.close('}');
}
Pose solid_pose(const ArmSolid& s) {
  const core::Mat3 R =
      (Eigen::AngleAxisd(s.rpy.z(), Vec3::UnitZ()) * Eigen::AngleAxisd(s.rpy.y(), Vec3::UnitY()) *
       Eigen::AngleAxisd(s.rpy.x(), Vec3::UnitX()))
          .toRotationMatrix();
  return core::make_pose(R, s.at);
}

/// MIME base64 (RFC 4648, with padding) of `bytes`, appended.
void append_base64(std::string& out, const std::uint8_t* bytes, std::size_t n) {
  static constexpr char kAlphabet[] =
      "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
  std::size_t i = 0;
  for (; i + 2 < n; i += 3) {
    const std::uint32_t v = (bytes[i] << 16) | (bytes[i + 1] << 8) | bytes[i + 2];
    for (int k = 18; k >= 0; k -= 6) out += kAlphabet[(v >> k) & 63u];
  }
  if (i < n) {
    const std::uint32_t v = (bytes[i] << 16) | (i + 1 < n ? bytes[i + 1] << 8 : 0);
    out += kAlphabet[(v >> 18) & 63u];
    out += kAlphabet[(v >> 12) & 63u];
    out += i + 1 < n ? kAlphabet[(v >> 6) & 63u] : '=';
    out += '=';
  }
}

core::McapWriter::Options writer_options() {
  core::McapWriter::Options o;
  o.library = "trackgrasp " + std::string(core::version());  // no host, no commit: reproducible
  return o;
}

}  // namespace

struct RunRecorder::Impl {
  Impl(const ArmRunConfig& config, const world::Track& tr, const core::StereoRig& r)
      : c(config),
        track(tr),
        rig(r),
        mcap(config.record_path, writer_options()),
        solids(arm_solids(config.world.gripper_length_m, config.control.gripper.open_width_m)),
        series(series_fields()) {}
  const ArmRunConfig& c;
  const world::Track& track;
  const core::StereoRig& rig;
  core::McapWriter mcap;
  std::vector<ArmSolid> solids;
  std::vector<SeriesField> series;
  std::vector<Vec3> track_points;  // the track's centre line (W), drawn as a line
  std::array<std::uint16_t, 2> image{}, annotations{}, calibration{};
  std::uint16_t tf = 0, scene = 0, state = 0, transitions = 0, series_channel = 0;
  JsonText j;
  std::vector<std::uint8_t> pixels;  // a frame's rows packed (step = width)
  std::size_t transitions_done = 0;
  std::int64_t cycles = 0;

  void add_channels();
  void write(std::uint16_t channel, std::uint64_t ns) { mcap.write(channel, ns, j.text()); }
  void write_transitions(const std::vector<ArmTransition>& all, std::optional<core::Ticks> upto);
  void write_tf(std::uint64_t ns, const world::WorldState& w);
  void write_scene(std::uint64_t ns, const ArmRow& row);
  void write_series(std::uint64_t ns, const ArmRow& row);
  void write_camera(std::uint64_t ns, int cam, const world::WorldState& w, const ArmRow& row,
                    const core::ConstImageView<std::uint8_t>& frame);
  void write_annotations(std::uint64_t ns, int cam, const world::WorldState& w, const ArmRow& row);
};

void RunRecorder::Impl::add_channels() {
  const std::uint16_t raw = mcap.add_schema("foxglove.RawImage", "jsonschema", raw_image_schema());
  const std::uint16_t ann =
      mcap.add_schema("foxglove.ImageAnnotations", "jsonschema", image_annotations_schema());
  const std::uint16_t cal =
      mcap.add_schema("foxglove.CameraCalibration", "jsonschema", camera_calibration_schema());
  const std::uint16_t ft =
      mcap.add_schema("foxglove.FrameTransform", "jsonschema", frame_transform_schema());
  const std::uint16_t su =
      mcap.add_schema("foxglove.SceneUpdate", "jsonschema", scene_update_schema());
  const std::uint16_t st = mcap.add_schema(
      "trackgrasp.SchemaState", "jsonschema",
      object("trackgrasp.SchemaState",
             {{"timestamp", time_schema()}, {"state", typed("string", "the grasp schema's state")}})
          .dump());
  const std::uint16_t tr =
      mcap.add_schema("trackgrasp.SchemaTransition", "jsonschema",
                      object("trackgrasp.SchemaTransition", {{"timestamp", time_schema()},
                                                             {"from", typed("string")},
                                                             {"to", typed("string")},
                                                             {"reason", typed("string")}})
                          .dump());
  const std::uint16_t se =
      mcap.add_schema("trackgrasp.Series", "jsonschema", series_schema(series));
  for (int i = 0; i < 2; ++i) {
    const std::string cam = "/camera_" + std::to_string(i);
    const auto u = static_cast<std::size_t>(i);
    image[u] = mcap.add_channel(raw, cam + "/image", "json");
    annotations[u] = mcap.add_channel(ann, cam + "/annotations", "json");
    calibration[u] = mcap.add_channel(cal, cam + "/calibration", "json");
  }
  tf = mcap.add_channel(ft, "/tf", "json");
  scene = mcap.add_channel(su, "/scene", "json");
  state = mcap.add_channel(st, "/schema/state", "json");
  transitions = mcap.add_channel(tr, "/schema/transitions", "json");
  series_channel = mcap.add_channel(se, "/series", "json");
}

void RunRecorder::Impl::write_transitions(const std::vector<ArmTransition>& all,
                                          std::optional<core::Ticks> upto) {
  for (; transitions_done < all.size(); ++transitions_done) {
    const ArmTransition& tr = all[transitions_done];
    const core::Ticks at = core::seconds_to_ticks(tr.t_s);
    if (upto && at > *upto) return;
    j.clear();
    j.open('{');
    put_time(j, ticks_to_ns(at));
    j.key("from").str(tr.from).key("to").str(tr.to).key("reason").str(tr.reason).close('}');
    write(transitions, ticks_to_ns(at));
  }
}

void RunRecorder::Impl::write_tf(std::uint64_t ns, const world::WorldState& w) {
  const auto X = arm_link_poses_W(c.world.X_WS, w.arm);
  const auto frame = [&](std::string_view parent, std::string_view child, const Pose& X_PC) {
    j.clear();
    j.open('{');
    put_time(j, ns);
    j.key("parent_frame_id").str(parent).key("child_frame_id").str(child);
    put_xyz(j, "translation", X_PC.translation());
    put_quaternion(j, "rotation", X_PC.linear());
    j.close('}');
    write(tf, ns);
  };
  frame("world", kArmLinkNames[0], X[0]);
  // Each link from its URDF parent: the chain, the tool's, the fingers' from the tool.
  for (std::size_t i = 1; i < kArmLinkNames.size(); ++i) {
    const std::size_t parent = i <= kToolLink ? i - 1 : static_cast<std::size_t>(kToolLink);
    frame(kArmLinkNames[parent], kArmLinkNames[i], X[parent].inverse() * X[i]);
  }
  frame("world", "train", w.train.X_WTrain);
  frame("world", "camera_0", rig.cameras[0].X_WC);
  frame("world", "camera_1", rig.cameras[1].X_WC);
}

void RunRecorder::Impl::write_scene(std::uint64_t ns, const ArmRow& row) {
  const world::WorldParams& p = c.world;
  j.clear();
  j.open('{').key("deletions").open('[').close(']').key("entities").open('[');
  open_entity(j, ns, "world", "table");
  j.key("cubes").open('[');
  put_solid(j, core::make_pose(core::Mat3::Identity(), p.table.centre_W - Vec3(0, 0, 0.01)),
            Vec3(p.table.size_x_m, p.table.size_y_m, 0.02), kTable, false);
  j.close(']').close('}');
  open_entity(j, ns, "world", "track");
  j.key("lines").open('[').open('{').key("type").integer(track.closed() ? 1 : 0);
  put_pose(j, Pose::Identity());
  j.key("thickness").num(0.01).key("scale_invariant").boolean(false).key("points").open('[');
  for (const Vec3& q : track_points) {
    j.open('{').key("x").num(q.x()).key("y").num(q.y()).key("z").num(q.z()).close('}');
  }
  j.close(']');
  put_color(j, "color", kTrack);
  j.key("colors").open('[').close(']').key("indices").open('[').close(']').close('}').close(']');
  j.close('}');
  open_entity(j, ns, "train", "train");
  j.key("cubes").open('[');
  put_solid(j, core::make_pose(core::Mat3::Identity(), Vec3(0, 0, 0.5 * p.train.height_m)),
            Vec3(p.train.length_m, p.train.width_m, p.train.height_m), kTrain, false);
  j.close(']').close('}');
  for (std::size_t link = 0; link < kArmLinkNames.size(); ++link) {
    if (link == 7) continue;  // the flange: a frame, no solid
    open_entity(j, ns, kArmLinkNames[link], kArmLinkNames[link]);
    for (const bool cylinders : {true, false}) {
      j.key(cylinders ? "cylinders" : "cubes").open('[');
      for (const ArmSolid& s : solids) {
        if (s.link != static_cast<int>(link) || (s.kind == ArmSolid::Kind::kCylinder) != cylinders)
          continue;
        const Vec3 size = cylinders ? Vec3(2 * s.size.x(), 2 * s.size.x(), s.size.z()) : s.size;
        put_solid(j, solid_pose(s), size, link >= kToolLink ? kGripper : kArm, cylinders);
      }
      j.close(']');
    }
    j.close('}');
  }
  // The host's prediction (the packet's point), the set point and the measurement, in W.
  open_entity(j, ns, "world", "markers");
  j.key("spheres").open('[');
  const auto sphere = [&](const Vec3& p_W, double d, const Rgba& color) {
    put_solid(j, core::make_pose(core::Mat3::Identity(), p_W), Vec3(d, d, d), color, false);
  };
  if (row.sent)
    sphere(row.host_prediction_W + Vec3(0, 0, 0.5 * p.train.height_m), 0.02, kPrediction);
  sphere(row.commanded_tool_W, 0.015, kSetpoint);
  if (row.measured) sphere(row.measured_W, 0.012, kCentroid);
  j.close(']').close('}');
  j.close(']').close('}');
  write(scene, ns);
}

void RunRecorder::Impl::write_series(std::uint64_t ns, const ArmRow& row) {
  std::optional<double> prediction_error_mm;
  if (row.sent) {
    const Pose X = train_at(c, track, core::seconds_to_ticks(row.host_prediction_t_s));
    const Vec3 e = row.host_prediction_W - X.translation();
    prediction_error_mm = 1e3 * std::hypot(e.x(), e.y());
  }
  const SeriesInputs in{row, prediction_error_mm};
  j.clear();
  j.open('{');
  put_time(j, ns);
  for (const SeriesField& f : series) {
    const std::optional<double> v = f.value(in);
    j.key(f.name);
    if (v)
      j.num(*v);
    else
      j.num(std::nan(""));  // null
  }
  j.close('}');
  write(series_channel, ns);
}

void RunRecorder::Impl::write_camera(std::uint64_t ns, int cam, const world::WorldState& w,
                                     const ArmRow& row,
                                     const core::ConstImageView<std::uint8_t>& frame) {
  const auto u = static_cast<std::size_t>(cam);
  const std::string_view frame_id = cam == 0 ? "camera_0" : "camera_1";
  pixels.resize(static_cast<std::size_t>(frame.width) * static_cast<std::size_t>(frame.height));
  for (int y = 0; y < frame.height; ++y)
    std::copy_n(frame.row(y), frame.width,
                pixels.data() + static_cast<std::size_t>(y) * frame.width);
  j.clear();
  j.open('{');
  put_time(j, ns);
  j.key("frame_id")
      .str(frame_id)
      .key("width")
      .integer(frame.width)
      .key("height")
      .integer(frame.height);
  j.key("encoding").str("mono8").key("step").integer(frame.width).key("data");
  append_base64(j.raw_begin_string(), pixels.data(), pixels.size());
  j.raw_end_string();
  j.close('}');
  write(image[u], ns);

  const core::PinholeCamera& pc = rig.cameras[u];
  j.clear();
  j.open('{');
  put_time(j, ns);
  j.key("frame_id").str(frame_id).key("width").integer(pc.width).key("height").integer(pc.height);
  j.key("distortion_model").str("plumb_bob").key("D").open('[');
  for (const double d : pc.dist) j.num(d);
  j.close(']').key("K").open('[');
  for (const double k : {pc.fx, 0.0, pc.cx, 0.0, pc.fy, pc.cy, 0.0, 0.0, 1.0}) j.num(k);
  j.close(']').key("R").open('[');
  for (const double r : {1.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0}) j.num(r);
  j.close(']').key("P").open('[');
  for (const double q : {pc.fx, 0.0, pc.cx, 0.0, 0.0, pc.fy, pc.cy, 0.0, 0.0, 0.0, 1.0, 0.0})
    j.num(q);
  j.close(']').close('}');
  write(calibration[u], ns);
  write_annotations(ns, cam, w, row);
}

/// As the loop's view draws them (loop_view.cpp): the true train centre, the centroids read out
/// this cycle (captured a latency ago), the host's prediction and the set point. Foxglove puts
/// (0, 0) at the top-left pixel's corner, the project at its centre (core/camera.hpp): +0.5.
void RunRecorder::Impl::write_annotations(std::uint64_t ns, int cam, const world::WorldState& w,
                                          const ArmRow& row) {
  const core::PinholeCamera& pc = rig.cameras[static_cast<std::size_t>(cam)];
  const double half_height = 0.5 * c.world.train.height_m;
  const auto point = [&](double u, double v) {
    j.open('{').key("x").num(u + 0.5).key("y").num(v + 0.5).close('}');
  };
  const auto circle = [&](const Vec3& p_W, double diameter, const Rgba& fill, const Rgba& outline) {
    core::Vec2 uv;
    if (!pc.project(p_W, uv, true)) return;
    j.open('{');
    put_time(j, ns);
    j.key("position");
    point(uv.x(), uv.y());
    j.key("diameter").num(diameter).key("thickness").num(1.5);
    put_color(j, "fill_color", fill);
    put_color(j, "outline_color", outline);
    j.close('}');
  };
  j.clear();
  j.open('{').key("circles").open('[');
  circle(w.train.X_WTrain * Vec3(0, 0, half_height), 4, kTruth, kTruth);
  if (row.sent) circle(row.host_prediction_W + Vec3(0, 0, half_height), 9, kNone, kPrediction);
  circle(row.commanded_tool_W, 6, kSetpoint, kSetpoint);
  j.close(']').key("points").open('[');
  const double u = row.uv_px[2 * static_cast<std::size_t>(cam)];
  const double v = row.uv_px[2 * static_cast<std::size_t>(cam) + 1];
  if (u >= 0 && v >= 0) {  // a cross: two segments
    j.open('{');
    put_time(j, ns);
    j.key("type").integer(4).key("points").open('[');
    point(u - 4, v);
    point(u + 4, v);
    point(u, v - 4);
    point(u, v + 4);
    j.close(']');
    put_color(j, "outline_color", kCentroid);
    j.key("outline_colors").open('[').close(']');
    put_color(j, "fill_color", kNone);
    j.key("thickness").num(1.5).close('}');
  }
  j.close(']').key("texts").open('[').open('{');
  put_time(j, ns);
  j.key("position");
  point(3.5, 13.5);
  char text[96];
  std::snprintf(text, sizeof text, "cam %d  t %.2f s  %s", cam, row.t_s, row.state.c_str());
  j.key("text").str(text).key("font_size").num(11);
  put_color(j, "text_color", kLabel);
  put_color(j, "background_color", kLabelBack);
  j.close('}').close(']').close('}');
  write(annotations[static_cast<std::size_t>(cam)], ns);
}

RunRecorder::RunRecorder(const ArmRunConfig& c, const world::Track& track,
                         const core::StereoRig& rig) {
  try {
    impl_ = std::make_unique<Impl>(c, track, rig);
  } catch (const core::Error& e) {
    throw core::Error("--record", c.record_path.string(),
                      "a file that can be written (" + e.expected() + ")");
  }
  Impl& m = *impl_;
  m.mcap.add_metadata("trackgrasp",
                      {{"version", std::string(core::version())},
                       {"mode", std::string(to_string(c.vision))},
                       {"filter", c.filter},
                       {"seed", std::to_string(c.seed)},
                       {"duration_s", std::to_string(c.duration_s)},
                       {"images_every_cycles", std::to_string(c.record_images_every)}});
  m.add_channels();
  constexpr int kTrackPoints = 200;
  for (int i = 0; i <= kTrackPoints; ++i)
    m.track_points.push_back(track.at(track.length_m() * i / kTrackPoints).p_W);
  if (track.closed()) m.track_points.pop_back();  // a loop closes itself
}

RunRecorder::~RunRecorder() = default;

void RunRecorder::cycle(core::Ticks t, const world::WorldState& w, const ArmRow& row,
                        const std::vector<ArmTransition>& transitions,
                        const std::array<core::ConstImageView<std::uint8_t>, 2>& frames) {
  Impl& m = *impl_;
  const std::uint64_t ns = ticks_to_ns(t);
  m.write_transitions(transitions, t);
  m.write_tf(ns, w);
  m.write_scene(ns, row);
  m.j.clear();
  m.j.open('{');
  put_time(m.j, ns);
  m.j.key("state").str(row.state).close('}');
  m.write(m.state, ns);
  m.write_series(ns, row);
  if (m.cycles % m.c.record_images_every == 0)
    for (int i = 0; i < 2; ++i) m.write_camera(ns, i, w, row, frames[static_cast<std::size_t>(i)]);
  ++m.cycles;
}

void RunRecorder::finish(const std::vector<ArmTransition>& transitions) {
  impl_->write_transitions(transitions, std::nullopt);
  impl_->mcap.finish();
}

}  // namespace trackgrasp::sim::detail
