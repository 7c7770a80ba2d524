// The `render:` and `cameras:` sections of a scenario file (scenario.hpp).
//
// Strict (core/yaml_reader.hpp): a typo in a scenario stops the run with the file and the
// dotted key, rather than silently falling back to a default.
#include "trackgrasp/render/scenario.hpp"

#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <limits>
#include <string>
#include <vector>

#include "trackgrasp/core/camera_info.hpp"
#include "trackgrasp/core/error.hpp"
#include "trackgrasp/core/yaml_reader.hpp"
#include "trackgrasp/render/default_rig.hpp"

namespace trackgrasp::render {
namespace {

using Reader = core::YamlReader;

}  // namespace

RenderParams load_render_params(const std::filesystem::path& scenario_file) {
  return load_render_params(Reader(scenario_file));
}

RenderParams load_render_params(const core::YamlReader& rd) {
  RenderParams p;
  const YAML::Node r = rd.section(rd.load(), "render");
  if (!r.IsDefined() || r.IsNull()) return p;
  rd.mapping(r, "render",
             {"width_px", "height_px", "gl", "msaa_samples", "distort", "near_m", "far_m",
              "noise_sigma_grey", "gain_flicker", "seed", "arm_q_rad", "jaw_opening_m"});
  const auto key = [](const char* k) { return std::string("render.") + k; };
  if (r["width_px"])
    p.width = static_cast<int>(rd.integer(r["width_px"], key("width_px"), 8, 4096));
  if (r["height_px"])
    p.height = static_cast<int>(rd.integer(r["height_px"], key("height_px"), 8, 4096));
  if (r["gl"])
    p.gl = rd.one_of<GlBackend>(r["gl"], key("gl"),
                                {{"osmesa", GlBackend::kOsmesa}, {"egl", GlBackend::kEgl}});
  if (r["msaa_samples"])
    p.msaa_samples = static_cast<int>(rd.integer(r["msaa_samples"], key("msaa_samples"), 0, 16));
  if (r["distort"]) p.distort = rd.boolean(r["distort"], key("distort"));
  if (r["near_m"]) p.near_m = rd.number_in(r["near_m"], key("near_m"), 1e-4, 1e3);
  if (r["far_m"]) p.far_m = rd.number_in(r["far_m"], key("far_m"), 1e-3, 1e5);
  if (p.far_m <= p.near_m) rd.fail(key("far_m"), "expected far_m > near_m");
  if (r["noise_sigma_grey"])
    p.sensor.noise_sigma_grey =
        rd.number_in(r["noise_sigma_grey"], key("noise_sigma_grey"), 0.0, 128.0);
  if (r["gain_flicker"])
    p.sensor.gain_flicker = rd.number_in(r["gain_flicker"], key("gain_flicker"), 0.0, 1.0);
  if (r["seed"])
    p.sensor.seed = static_cast<std::uint64_t>(
        rd.integer(r["seed"], key("seed"), 0, std::numeric_limits<std::int64_t>::max()));
  if (r["arm_q_rad"]) {
    const auto q = rd.numbers(r["arm_q_rad"], key("arm_q_rad"), 6, "[q1, ..., q6]");
    std::copy(q.begin(), q.end(), p.arm_q_rad.begin());
  }
  if (r["jaw_opening_m"])
    p.jaw_opening_m = rd.number_in(r["jaw_opening_m"], key("jaw_opening_m"), 0.0, 0.3);
  return p;
}

core::StereoRig load_rig(const std::filesystem::path& scenario_file,
                         const world::WorldParams& world, const RenderParams& params) {
  return load_rig(Reader(scenario_file), world, params);
}

namespace {

// A file a `cameras:` key names: relative paths from the scenario's folder; a regular file.
std::filesystem::path named_file(const Reader& rd, const YAML::Node& n, const std::string& key) {
  std::filesystem::path p = rd.text(n, key);
  if (p.is_relative()) p = rd.path().parent_path() / p;
  std::error_code ec;
  if (!std::filesystem::is_regular_file(p, ec)) rd.fail(key, "no such file: " + p.string());
  return p;
}

// cameras: {camera_info: [left.yaml, right.yaml], extrinsics: extrinsics.yml, X_WC0: [16]}.
core::StereoRig camera_info_rig(const Reader& rd, const YAML::Node& c) {
  const YAML::Node info = c["camera_info"];
  if (!info.IsSequence() || info.size() != 2)
    rd.fail("cameras.camera_info",
            "expected [left.yaml, right.yaml] (ROS camera_info of camera 0 and camera 1), got " +
                core::describe_yaml(info));
  if (!c["extrinsics"])
    rd.fail("cameras.extrinsics", "required with camera_info: OpenCV's extrinsics.yml (R, T)");
  const auto left = named_file(rd, info[0], "cameras.camera_info[0]");
  const auto right = named_file(rd, info[1], "cameras.camera_info[1]");
  const auto extrinsics = named_file(rd, c["extrinsics"], "cameras.extrinsics");
  core::Pose X_WC0 = core::Pose::Identity();
  if (c["X_WC0"]) {
    const auto v = rd.numbers(c["X_WC0"], "cameras.X_WC0", 16, "[16 numbers, X_WC0 row by row]");
    X_WC0 = core::pose_from_matrix(
        Eigen::Map<const Eigen::Matrix<double, 4, 4, Eigen::RowMajor>>(v.data()), rd.file(),
        "cameras.X_WC0");
  }
  return core::read_camera_info_rig(left, right, extrinsics, X_WC0);  // errors name those files
}

// cameras: {camera0: {...}, camera1: {...}}: the default rig's image size, cameras looking at
// target_W from eye_W.
core::StereoRig inline_rig(const Reader& rd, const YAML::Node& c, core::StereoRig rig) {
  for (int i = 0; i < 2; ++i) {
    const std::string key = "cameras.camera" + std::to_string(i);
    const YAML::Node n = c["camera" + std::to_string(i)];
    if (!n.IsMap()) rd.fail(key, "expected a mapping, got " + core::describe_yaml(n));
    rd.mapping(n, key, {"K", "D", "eye_W", "target_W", "up_W"});
    core::PinholeCamera& cam = rig.cameras[static_cast<std::size_t>(i)];
    if (!n["K"] || !n["eye_W"] || !n["target_W"])
      rd.fail(key, "expected K, eye_W and target_W (D and up_W are optional)");
    const auto K = rd.numbers(n["K"], key + ".K", 4, "[fx, fy, cx, cy]");
    if (!(K[0] > 0 && K[1] > 0)) rd.fail(key + ".K", "expected fx > 0 and fy > 0");
    cam.fx = K[0];
    cam.fy = K[1];
    cam.cx = K[2];
    cam.cy = K[3];
    if (n["D"]) {
      const auto D = rd.numbers(n["D"], key + ".D", 5, "[k1, k2, p1, p2, k3]");
      std::copy(D.begin(), D.end(), cam.dist.begin());
    }
    const core::Vec3 eye = rd.vec3(n["eye_W"], key + ".eye_W");
    const core::Vec3 target = rd.vec3(n["target_W"], key + ".target_W");
    const core::Vec3 up = n["up_W"] ? rd.vec3(n["up_W"], key + ".up_W") : core::Vec3(0, 0, 1);
    if ((target - eye).norm() < 1e-6)
      rd.fail(key + ".target_W", "expected a point away from eye_W");
    if ((target - eye).normalized().cross(up).norm() < 1e-6)
      rd.fail(key + ".up_W", "expected a direction not along the line of sight");
    cam.X_WC = core::look_at(eye, target, up);
  }
  return rig;
}

}  // namespace

core::StereoRig load_rig(const core::YamlReader& rd, const world::WorldParams& world,
                         const RenderParams& params) {
  const YAML::Node c = rd.section(rd.load(), "cameras");
  if (!c.IsDefined() || c.IsNull()) return default_rig(world, params.width, params.height);
  rd.mapping(c, "cameras",
             {"rig_file", "camera_info", "extrinsics", "X_WC0", "camera0", "camera1"});
  const int sources =
      (c["rig_file"] ? 1 : 0) + (c["camera_info"] ? 1 : 0) + (c["camera0"] || c["camera1"] ? 1 : 0);
  const std::string choices = "rig_file, camera_info (+ extrinsics, X_WC0), or camera0 and camera1";
  if (sources != 1) rd.fail("cameras", "expected one of " + choices);
  if (!c["camera_info"] && (c["extrinsics"] || c["X_WC0"]))
    rd.fail(c["extrinsics"] ? "cameras.extrinsics" : "cameras.X_WC0",
            "goes with camera_info (expected one of " + choices + ")");
  if (c["rig_file"])  // its errors name the rig file and its key
    return core::read_rig(named_file(rd, c["rig_file"], "cameras.rig_file"));
  if (c["camera_info"]) return camera_info_rig(rd, c);
  if (!c["camera0"] || !c["camera1"]) rd.fail("cameras", "expected both camera0 and camera1");
  return inline_rig(rd, c, default_rig(world, params.width, params.height));
}

}  // namespace trackgrasp::render
