// The `world:` section of a scenario file: reading (strict) and writing (every field).
//
// Strict (core/yaml_reader.hpp): every key known, every value of the right type, finite and
// in range; errors name the file and the dotted key (world.track.radius_m).
// The dotted keys are the struct paths of WorldParams, except where the file uses other units
// than the struct (knot times: seconds in the file, ticks in memory — DESIGN §3: seconds live at
// the edges only) or another representation (X_WS: position + roll-pitch-yaw).
#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <array>
#include <charconv>
#include <cmath>
#include <cstdint>
#include <fstream>
#include <limits>
#include <map>
#include <sstream>
#include <string>
#include <system_error>
#include <vector>

#include "trackgrasp/core/error.hpp"
#include "trackgrasp/core/yaml_reader.hpp"
#include "trackgrasp/world/world.hpp"

namespace trackgrasp::world {
namespace {

// Knot times beyond this are surely a unit mistake, and stay far from Ticks overflow.
constexpr double kMaxKnotTimeS = 1.0e6;

using Fields = core::YamlFields;
using Reader = core::YamlReader;
using core::describe_yaml;

Pose pose_from_rpy(const Vec3& p, const Vec3& rpy) {
  // R = Rz(yaw) · Ry(pitch) · Rx(roll): roll, pitch, yaw about the fixed axes x, y, z.
  const core::Mat3 R =
      (Eigen::AngleAxisd(rpy.z(), Vec3::UnitZ()) * Eigen::AngleAxisd(rpy.y(), Vec3::UnitY()) *
       Eigen::AngleAxisd(rpy.x(), Vec3::UnitX()))
          .toRotationMatrix();
  return core::make_pose(R, p);
}

Vec3 rpy_from_rotation(const core::Mat3& R) {
  const double pitch = std::asin(std::clamp(-R(2, 0), -1.0, 1.0));
  if (std::abs(R(2, 0)) > 1.0 - 1e-12) {
    // Gimbal lock (pitch = ±90°): only roll − yaw (or + yaw) is defined; put it all in yaw.
    return Vec3(0.0, pitch, std::atan2(-R(0, 1), R(1, 1)));
  }
  return Vec3(std::atan2(R(2, 1), R(2, 2)), pitch, std::atan2(R(1, 0), R(0, 0)));
}

void read_pose(const Reader& r, const Fields& f, const std::string& sec, const char* name,
               Pose& out) {
  const auto it = f.find(name);
  if (it == f.end()) return;
  const std::string key = sec + "." + name;
  const Fields pf = r.mapping(it->second, key, {"p_m", "rpy_rad"});
  Vec3 p = out.translation();
  Vec3 rpy = rpy_from_rotation(out.linear());
  r.point(pf, key, "p_m", p);
  r.point(pf, key, "rpy_rad", rpy);
  out = pose_from_rpy(p, rpy);
}

void read_speed(const Reader& r, const Fields& f, const std::string& sec, SpeedProfile& out) {
  const auto it = f.find("speed");
  if (it == f.end()) return;
  const std::string key = sec + ".speed";
  const Fields sf = r.mapping(it->second, key, {"knots"});
  const auto kit = sf.find("knots");
  if (kit == sf.end()) return;
  const std::string kkey = key + ".knots";
  const YAML::Node& list = kit->second;
  // An empty list is allowed and means what it means in memory: no knots, the train stands.
  if (!list.IsSequence())
    r.fail(kkey, "expected a list of {t_s, v_mps} knots, got " + describe_yaml(list));
  std::vector<SpeedKnot> knots;
  for (std::size_t i = 0; i < list.size(); ++i) {
    const std::string ik = kkey + "[" + std::to_string(i) + "]";
    const Fields kf = r.mapping(list[i], ik, {"t_s", "v_mps"});
    if (!list[i].IsMap() || kf.count("t_s") == 0 || kf.count("v_mps") == 0)
      r.fail(ik, "expected a knot {t_s: seconds, v_mps: metres per second}, got " +
                     describe_yaml(list[i]));
    const double t_s = r.number(kf.at("t_s"), ik + ".t_s");
    if (t_s < 0.0 || t_s > kMaxKnotTimeS)
      r.fail(ik + ".t_s",
             "expected a time in seconds in [0, 1e6], got " + describe_yaml(kf.at("t_s")));
    SpeedKnot k;
    k.t = core::seconds_to_ticks(t_s);
    k.v_mps = r.number(kf.at("v_mps"), ik + ".v_mps");
    if (!knots.empty() && k.t <= knots.back().t)
      r.fail(ik + ".t_s",
             "expected knot times that increase strictly (rounded to ticks of 1/6,000,000 s), "
             "got " +
                 describe_yaml(kf.at("t_s")) + " after the previous knot");
    knots.push_back(k);
  }
  out.knots = std::move(knots);
}

void read_segments(const Reader& r, const YAML::Node& list, const std::string& key,
                   std::vector<TrackSegment>& out) {
  if (!list.IsSequence())
    r.fail(key, "expected a list of {length_m, curvature_1pm, curvature_end_1pm} segments, got " +
                    describe_yaml(list));
  out.clear();
  for (std::size_t i = 0; i < list.size(); ++i) {
    const std::string ik = key + "[" + std::to_string(i) + "]";
    const Fields f = r.mapping(list[i], ik, {"length_m", "curvature_1pm", "curvature_end_1pm"});
    if (f.count("length_m") == 0) r.fail(ik + ".length_m", "expected a segment's length (m)");
    TrackSegment g;
    g.length_m = r.number_in(f.at("length_m"), ik + ".length_m", 1e-6, 100.0);
    r.in_range(f, ik, "curvature_1pm", -1000.0, 1000.0, g.curvature_1pm);
    if (const auto e = f.find("curvature_end_1pm"); e != f.end())
      g.curvature_end_1pm = r.number_in(e->second, ik + ".curvature_end_1pm", -1000.0, 1000.0);
    out.push_back(g);
  }
}

void read_track(const Reader& r, const YAML::Node& node, TrackParams& t) {
  const std::string s = "world.track";
  const Fields f =
      r.mapping(node, s,
                {"kind", "straight_m", "radius_m", "centre_W", "yaw_rad", "long_axis_yaw0_rad",
                 "closed", "start_W", "start_heading_rad", "segments", "random"});
  if (const auto it = f.find("kind"); it != f.end())
    t.kind = r.one_of<TrackKind>(it->second, s + ".kind",
                                 {{"stadium", TrackKind::kStadium},
                                  {"segments", TrackKind::kSegments},
                                  {"random", TrackKind::kRandom}});
  r.non_negative(f, s, "straight_m", t.straight_m);
  r.positive(f, s, "radius_m", t.radius_m);
  r.point(f, s, "centre_W", t.centre_W);
  r.any(f, s, "yaw_rad", t.yaw_rad);
  r.any(f, s, "long_axis_yaw0_rad", t.long_axis_yaw0_rad);
  if (const auto it = f.find("closed"); it != f.end())
    t.closed = r.boolean(it->second, s + ".closed");
  r.point(f, s, "start_W", t.start_W);
  r.any(f, s, "start_heading_rad", t.start_heading_rad);
  if (const auto it = f.find("segments"); it != f.end())
    read_segments(r, it->second, s + ".segments", t.segments);
  if (const auto it = f.find("random"); it != f.end()) {
    const std::string rs = s + ".random";
    const Fields g = r.mapping(it->second, rs, {"seed", "length_m", "max_curvature_1pm"});
    if (const auto sd = g.find("seed"); sd != g.end())
      t.random.seed = static_cast<std::uint64_t>(
          r.integer(sd->second, rs + ".seed", 0, std::numeric_limits<std::int64_t>::max()));
    r.in_range(g, rs, "length_m", 0.5, 3.0, t.random.length_m);
    r.in_range(g, rs, "max_curvature_1pm", 2.0, 50.0, t.random.max_curvature_1pm);
  }
  if (t.kind == TrackKind::kSegments && t.segments.empty())
    r.fail(s + ".segments", "expected at least one segment with kind: segments");
  try {
    const Track check(t);  // closure, the random draw
  } catch (const core::Error& e) {
    r.fail(s + "." + e.field(), e.expected());
  }
}

void read_table(const Reader& r, const Fields& wf, TableParams& table) {
  const auto it = wf.find("table");
  if (it == wf.end()) return;
  const std::string s = "world.table";
  const Fields f = r.mapping(it->second, s, {"size_x_m", "size_y_m", "centre_W", "texture_seed"});
  r.positive(f, s, "size_x_m", table.size_x_m);
  r.positive(f, s, "size_y_m", table.size_y_m);
  r.point(f, s, "centre_W", table.centre_W);
  r.seed(f, s, "texture_seed", table.texture_seed);
}

WorldParams read_world(const Reader& r, const YAML::Node& node) {
  WorldParams p = default_world_params();
  const std::string w = "world";
  const Fields wf =
      r.mapping(node, w, {"X_WS", "gripper_length_m", "table", "track", "train", "light"});
  read_pose(r, wf, w, "X_WS", p.X_WS);
  r.non_negative(wf, w, "gripper_length_m", p.gripper_length_m);

  read_table(r, wf, p.table);
  if (const auto it = wf.find("track"); it != wf.end()) read_track(r, it->second, p.track);
  if (const auto it = wf.find("train"); it != wf.end()) {
    const std::string s = w + ".train";
    const Fields f = r.mapping(
        it->second, s, {"length_m", "width_m", "height_m", "s0_m", "speed", "texture_seed"});
    r.positive(f, s, "length_m", p.train.length_m);
    r.positive(f, s, "width_m", p.train.width_m);
    r.positive(f, s, "height_m", p.train.height_m);
    r.any(f, s, "s0_m", p.train.s0_m);
    read_speed(r, f, s, p.train.speed);
    r.seed(f, s, "texture_seed", p.train.texture_seed);
  }
  if (const auto it = wf.find("light"); it != wf.end()) {
    const std::string s = w + ".light";
    const Fields f = r.mapping(it->second, s, {"p_W", "ambient", "diffuse"});
    r.point(f, s, "p_W", p.light.p_W);
    r.fraction(f, s, "ambient", p.light.ambient);
    r.fraction(f, s, "diffuse", p.light.diffuse);
  }
  p.track.random.region = tool_reach_region(p);  // this world's table and axis 1
  return p;
}

// Shortest text that reads back as the same double (std::to_chars), with a ".0" on integral
// values so that a reader sees a real number.
std::string num(double v) {
  if (v == 0.0) v = 0.0;  // write −0 (e.g. asin(−0) in rpy) as 0
  std::array<char, 64> buf{};
  const auto res = std::to_chars(buf.data(), buf.data() + buf.size(), v);
  std::string s(buf.data(), res.ptr);
  if (s.find_first_of(".eEn") == std::string::npos) s += ".0";
  return s;
}
// Appended piece by piece: GCC 12 at -O3 reports a false -Wrestrict for "[" + std::string
// (GCC bug 105329).
std::string vec(const Vec3& v) {
  std::string s = "[";
  s += num(v.x());
  s += ", ";
  s += num(v.y());
  s += ", ";
  s += num(v.z());
  s += "]";
  return s;
}

void write_track(std::ostream& o, const TrackParams& t) {
  if (t.kind == TrackKind::kSegments) {
    o << "    kind: segments\n"
      << "    closed: " << (t.closed ? "true" : "false") << "\n"
      << "    start_W: " << vec(t.start_W) << "\n"
      << "    start_heading_rad: " << num(t.start_heading_rad) << "\n"
      << "    segments:\n";
    for (const TrackSegment& g : t.segments) {
      o << "      - {length_m: " << num(g.length_m) << ", curvature_1pm: " << num(g.curvature_1pm);
      if (g.curvature_end_1pm) o << ", curvature_end_1pm: " << num(*g.curvature_end_1pm);
      o << "}\n";
    }
    return;
  }
  if (t.kind == TrackKind::kRandom) {
    o << "    kind: random\n"
      << "    centre_W: " << vec(t.centre_W) << "\n"
      << "    yaw_rad: " << num(t.yaw_rad) << "\n"
      << "    random: {seed: " << t.random.seed << ", length_m: " << num(t.random.length_m)
      << ", max_curvature_1pm: " << num(t.random.max_curvature_1pm) << "}\n";
    return;
  }
  o << "    straight_m: " << num(t.straight_m) << "\n"
    << "    radius_m: " << num(t.radius_m) << "\n"
    << "    centre_W: " << vec(t.centre_W) << "\n"
    << "    yaw_rad: " << num(t.yaw_rad) << "\n"
    << "    long_axis_yaw0_rad: " << num(t.long_axis_yaw0_rad) << "\n";
}

}  // namespace

WorldParams load_world_params(const std::filesystem::path& scenario_file) {
  return load_world_params(Reader(scenario_file));
}

WorldParams load_world_params(const core::YamlReader& r) {
  return read_world(r, r.section(r.load(), "world"));
}

TrackParams load_track_params(const std::filesystem::path& scenario_file) {
  const Reader r(scenario_file);
  const YAML::Node world = r.section(r.load(), "world");
  const std::string key = "world.track";
  std::vector<YAML::Node> found;  // (a Node assigned twice would rebind what it refers to)
  if (world.IsMap())
    for (const auto& kv : world)
      if (kv.first.IsScalar() && kv.first.Scalar() == "track") found.push_back(kv.second);
  if (found.empty())
    r.fail(key, "a track: mapping under world: (kind stadium, segments or random), got none");
  if (found.size() > 1) r.fail(key, "one track: under world:, got it twice");
  TrackParams t = default_world_params().track;
  read_track(r, found.front(), t);
  // The random track's region: this file's table and axis 1 (world.X_WS), read as
  // load_world_params reads them; the world's other keys stay unread.
  WorldParams place = default_world_params();
  Fields wf;
  for (const auto& kv : world)
    if (kv.first.IsScalar() && (kv.first.Scalar() == "X_WS" || kv.first.Scalar() == "table"))
      wf[kv.first.Scalar()] = kv.second;
  read_pose(r, wf, "world", "X_WS", place.X_WS);
  read_table(r, wf, place.table);
  t.random.region = tool_reach_region(place);
  return t;
}

std::string world_params_to_yaml(const WorldParams& p) {
  std::ostringstream o;
  const Vec3 rpy = rpy_from_rotation(p.X_WS.linear());
  o << "world:\n"
    << "  X_WS:\n"
    << "    p_m: " << vec(p.X_WS.translation()) << "\n"
    << "    rpy_rad: " << vec(rpy) << "\n"
    << "  gripper_length_m: " << num(p.gripper_length_m) << "\n"
    << "  table:\n"
    << "    size_x_m: " << num(p.table.size_x_m) << "\n"
    << "    size_y_m: " << num(p.table.size_y_m) << "\n"
    << "    centre_W: " << vec(p.table.centre_W) << "\n"
    << "    texture_seed: " << p.table.texture_seed << "\n"
    << "  track:\n";
  write_track(o, p.track);
  o << "  train:\n"
    << "    length_m: " << num(p.train.length_m) << "\n"
    << "    width_m: " << num(p.train.width_m) << "\n"
    << "    height_m: " << num(p.train.height_m) << "\n"
    << "    s0_m: " << num(p.train.s0_m) << "\n"
    << "    texture_seed: " << p.train.texture_seed << "\n"
    << "    speed:\n"
    << "      knots:" << (p.train.speed.knots.empty() ? " []" : "") << "\n";
  for (const SpeedKnot& k : p.train.speed.knots)
    o << "        - {t_s: " << num(core::ticks_to_seconds(k.t)) << ", v_mps: " << num(k.v_mps)
      << "}\n";
  o << "  light:\n"
    << "    p_W: " << vec(p.light.p_W) << "\n"
    << "    ambient: " << num(p.light.ambient) << "\n"
    << "    diffuse: " << num(p.light.diffuse) << "\n";
  return o.str();
}

}  // namespace trackgrasp::world
