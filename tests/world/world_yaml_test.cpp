#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include "support/test_support.hpp"
#include "trackgrasp/core/error.hpp"
#include "trackgrasp/world/world.hpp"

namespace trackgrasp::world {
namespace {

namespace fs = std::filesystem;
using core::kTicksPerSecond;

// X_WS goes through roll-pitch-yaw and back: a few ulps of O(1) trigonometry.
constexpr double kRotationTol = 1e-14;

fs::path default_scenario() { return testing::repo_scenario("default.yaml"); }

class WorldYaml : public ::testing::Test {
 protected:
  void SetUp() override { dir_ = testing::make_scratch_dir("world_yaml"); }
  void TearDown() override {
    if (!HasFailure()) fs::remove_all(dir_);
  }
  fs::path write(const std::string& text, const std::string& name = "scenario.yml") {
    const fs::path f = dir_ / name;
    std::ofstream(f) << text;
    return f;
  }
  fs::path dir_;
};

void expect_same(const WorldParams& a, const WorldParams& b) {
  EXPECT_EQ(a.table.size_x_m, b.table.size_x_m);
  EXPECT_EQ(a.table.size_y_m, b.table.size_y_m);
  EXPECT_TRUE(a.table.centre_W == b.table.centre_W);
  EXPECT_EQ(a.table.texture_seed, b.table.texture_seed);
  EXPECT_EQ(a.track.straight_m, b.track.straight_m);
  EXPECT_EQ(a.track.radius_m, b.track.radius_m);
  EXPECT_TRUE(a.track.centre_W == b.track.centre_W);
  EXPECT_EQ(a.track.yaw_rad, b.track.yaw_rad);
  EXPECT_EQ(a.track.long_axis_yaw0_rad, b.track.long_axis_yaw0_rad);
  EXPECT_EQ(a.train.length_m, b.train.length_m);
  EXPECT_EQ(a.train.width_m, b.train.width_m);
  EXPECT_EQ(a.train.height_m, b.train.height_m);
  EXPECT_EQ(a.train.s0_m, b.train.s0_m);
  EXPECT_EQ(a.train.texture_seed, b.train.texture_seed);
  ASSERT_EQ(a.train.speed.knots.size(), b.train.speed.knots.size());
  for (std::size_t i = 0; i < a.train.speed.knots.size(); ++i) {
    EXPECT_EQ(a.train.speed.knots[i].t, b.train.speed.knots[i].t) << "knot " << i;
    EXPECT_EQ(a.train.speed.knots[i].v_mps, b.train.speed.knots[i].v_mps) << "knot " << i;
  }
  EXPECT_TRUE(a.light.p_W == b.light.p_W);
  EXPECT_EQ(a.light.ambient, b.light.ambient);
  EXPECT_EQ(a.light.diffuse, b.light.diffuse);
  EXPECT_TRUE(a.X_WS.translation() == b.X_WS.translation());
  EXPECT_LT((a.X_WS.linear() - b.X_WS.linear()).cwiseAbs().maxCoeff(), kRotationTol);
  EXPECT_EQ(a.gripper_length_m, b.gripper_length_m);
}

WorldParams unusual_params() {
  WorldParams p;
  p.table = {2.1, 0.95, Vec3(1.05, -0.125, -0.02), 99};
  p.track.straight_m = 0.45;
  p.track.radius_m = 0.123456789;
  p.track.centre_W = Vec3(0.6, 0.05, 0.015);
  p.track.yaw_rad = -0.1;
  p.track.long_axis_yaw0_rad = 1.4;
  p.train.length_m = 0.2;
  p.train.width_m = 0.045;
  p.train.height_m = 0.07;
  p.train.s0_m = 0.75;
  p.train.texture_seed = 4294967295u;
  p.train.speed.knots = {{0, 0.1}, {3 * kTicksPerSecond + 1, 0.3}, {1234567891, -0.25}};
  p.light = {Vec3(-0.4, 0.9, 1.7), 0.2, 0.8};
  p.X_WS = core::make_pose(
      (Eigen::AngleAxisd(0.3, Vec3::UnitZ()) * Eigen::AngleAxisd(-0.05, Vec3::UnitY()) *
       Eigen::AngleAxisd(0.02, Vec3::UnitX()))
          .toRotationMatrix(),
      Vec3(-0.01, 0.02, 0.33));
  p.gripper_length_m = 0.17;
  return p;
}

TEST_F(WorldYaml, ShippedDefaultScenarioSpellsOutExactlyTheDefaults) {
  ASSERT_TRUE(fs::exists(default_scenario())) << default_scenario();
  expect_same(load_world_params(default_scenario()), default_world_params());
}

TEST_F(WorldYaml, WrittenParamsReadBackToTheSameValues) {
  const WorldParams p = unusual_params();
  const std::string text = world_params_to_yaml(p);
  expect_same(load_world_params(write(text)), p);
  // Beside other sections, as in a full scenario file.
  expect_same(load_world_params(write("cameras:\n  fx_px: 300\n" + text + "render: {noise: 2}\n")),
              p);
}

TEST_F(WorldYaml, HandWrittenFileSetsEveryField) {
  const fs::path f = write(R"(world:
  X_WS: {p_m: [0.1, -0.2, 0.4], rpy_rad: [0, 0, 1.5707963267948966]}
  gripper_length_m: 0.12
  table: {size_x_m: 2, size_y_m: 3, centre_W: [1, 2, -0.5], texture_seed: 11}
  track: {straight_m: 0.5, radius_m: 0.2, centre_W: [0.6, 0.1, 0.02], yaw_rad: 0.3,
          long_axis_yaw0_rad: 2}
  train:
    length_m: 0.16
    width_m: 0.04
    height_m: 0.05
    s0_m: -0.3
    texture_seed: 12
    speed:
      knots:
        - {t_s: 0.5, v_mps: 0.1}
        - {t_s: 2.25, v_mps: -0.3}
  light: {p_W: [1, 1, 3], ambient: 0.5, diffuse: 0.25}
)");
  const WorldParams p = load_world_params(f);
  EXPECT_TRUE(p.X_WS.translation() == Vec3(0.1, -0.2, 0.4));
  EXPECT_LT((p.X_WS.linear() * Vec3::UnitX() - Vec3::UnitY()).norm(), kRotationTol);
  EXPECT_EQ(p.gripper_length_m, 0.12);
  EXPECT_EQ(p.table.size_x_m, 2.0);
  EXPECT_EQ(p.table.size_y_m, 3.0);
  EXPECT_TRUE(p.table.centre_W == Vec3(1, 2, -0.5));
  EXPECT_EQ(p.table.texture_seed, 11u);
  EXPECT_EQ(p.track.straight_m, 0.5);
  EXPECT_EQ(p.track.radius_m, 0.2);
  EXPECT_TRUE(p.track.centre_W == Vec3(0.6, 0.1, 0.02));
  EXPECT_EQ(p.track.yaw_rad, 0.3);
  EXPECT_EQ(p.track.long_axis_yaw0_rad, 2.0);
  EXPECT_EQ(p.train.length_m, 0.16);
  EXPECT_EQ(p.train.width_m, 0.04);
  EXPECT_EQ(p.train.height_m, 0.05);
  EXPECT_EQ(p.train.s0_m, -0.3);
  EXPECT_EQ(p.train.texture_seed, 12u);
  ASSERT_EQ(p.train.speed.knots.size(), 2u);
  EXPECT_EQ(p.train.speed.knots[0].t, kTicksPerSecond / 2);
  EXPECT_EQ(p.train.speed.knots[0].v_mps, 0.1);
  EXPECT_EQ(p.train.speed.knots[1].t, 9 * kTicksPerSecond / 4);
  EXPECT_EQ(p.train.speed.knots[1].v_mps, -0.3);
  EXPECT_TRUE(p.light.p_W == Vec3(1, 1, 3));
  EXPECT_EQ(p.light.ambient, 0.5);
  EXPECT_EQ(p.light.diffuse, 0.25);
}

TEST_F(WorldYaml, MissingFieldsKeepTheirDefaults) {
  const WorldParams d = default_world_params();
  expect_same(load_world_params(write("")), d);               // an empty file
  expect_same(load_world_params(write("cameras: {}\n")), d);  // no world section
  expect_same(load_world_params(write("world:\n")), d);       // an empty one
  WorldParams p =
      load_world_params(write("world: {track: {radius_m: 0.2}, X_WS: {p_m: [0, 0, 0.5]}}\n"));
  EXPECT_EQ(p.track.radius_m, 0.2);
  EXPECT_EQ(p.track.straight_m, d.track.straight_m);
  EXPECT_EQ(p.X_WS.translation().z(), 0.5);
  EXPECT_TRUE(p.X_WS.linear() == d.X_WS.linear());  // the rotation kept its default
  p.track.radius_m = d.track.radius_m;
  p.X_WS = d.X_WS;
  expect_same(p, d);
}

TEST_F(WorldYaml, MissingFileIsAnErrorNamingIt) {
  const fs::path f = dir_ / "no_such_scenario.yml";
  try {
    load_world_params(f);
    FAIL() << "no error";
  } catch (const core::Error& e) {
    EXPECT_EQ(e.source(), f.string());
    EXPECT_NE(std::string(e.what()).find("no_such_scenario.yml"), std::string::npos);
  }
}

TEST_F(WorldYaml, InvalidYamlIsAnErrorNamingTheFileAndLine) {
  const fs::path f = write("world:\n  track: {radius_m: [0.1, \n");
  try {
    load_world_params(f);
    FAIL() << "no error";
  } catch (const core::Error& e) {
    EXPECT_EQ(e.source(), f.string());
    EXPECT_NE(e.expected().find("line"), std::string::npos) << e.what();
  }
}

struct BadCase {
  const char* yaml;      // the whole file
  const char* key;       // the dotted key the error must name
  const char* expected;  // a phrase the message must contain
};

TEST_F(WorldYaml, EveryMalformedFieldIsAnErrorNamingFileAndKey) {
  const std::vector<BadCase> cases = {
      // wrong type
      {"world: {track: {radius_m: abc}}", "world.track.radius_m", "expected a number"},
      {"world: {track: {radius_m: '0.15'}}", "world.track.radius_m", "string"},
      {"world: {track: {radius_m: [0.15]}}", "world.track.radius_m", "expected a number"},
      {"world: {track: {radius_m: }}", "world.track.radius_m", "got nothing"},
      {"world: {track: {radius_m: 0.15m}}", "world.track.radius_m", "expected a number"},
      {"world: {track: {centre_W: [1, 2]}}", "world.track.centre_W", "3 numbers"},
      {"world: {track: {centre_W: [1, x, 2]}}", "world.track.centre_W[1]", "expected a number"},
      {"world: {track: {centre_W: 1}}", "world.track.centre_W", "3 numbers"},
      {"world: {table: {texture_seed: 3.5}}", "world.table.texture_seed", "integer"},
      {"world: {table: {texture_seed: -1}}", "world.table.texture_seed", "integer"},
      {"world: {train: {texture_seed: 4294967296}}", "world.train.texture_seed", "integer"},
      {"world: 5", "world", "mapping"},
      {"world: {track: [1, 2]}", "world.track", "mapping"},
      {"world: {X_WS: [0, 0, 0.31]}", "world.X_WS", "mapping"},
      {"world: {train: {speed: {knots: 5}}}", "world.train.speed.knots", "list"},
      {"world: {train: {speed: {knots: [5]}}}", "world.train.speed.knots[0]", "mapping"},
      {"world: {train: {speed: {knots: [{t_s: 0}]}}}", "world.train.speed.knots[0]", "v_mps"},
      // not finite
      {"world: {track: {radius_m: .nan}}", "world.track.radius_m", "finite"},
      {"world: {track: {straight_m: .inf}}", "world.track.straight_m", "finite"},
      {"world: {track: {yaw_rad: -.inf}}", "world.track.yaw_rad", "finite"},
      {"world: {X_WS: {rpy_rad: [0, 0, .nan]}}", "world.X_WS.rpy_rad[2]", "finite"},
      {"world: {train: {speed: {knots: [{t_s: 0, v_mps: .nan}]}}}",
       "world.train.speed.knots[0].v_mps", "finite"},
      // out of range
      {"world: {track: {radius_m: -0.15}}", "world.track.radius_m", "positive"},
      {"world: {track: {radius_m: 0}}", "world.track.radius_m", "positive"},
      {"world: {track: {straight_m: -0.01}}", "world.track.straight_m", ">= 0"},
      {"world: {table: {size_x_m: 0}}", "world.table.size_x_m", "positive"},
      {"world: {train: {height_m: -0.06}}", "world.train.height_m", "positive"},
      {"world: {gripper_length_m: -0.15}", "world.gripper_length_m", ">= 0"},
      {"world: {light: {ambient: 1.5}}", "world.light.ambient", "[0, 1]"},
      {"world: {light: {diffuse: -0.1}}", "world.light.diffuse", "[0, 1]"},
      {"world: {train: {speed: {knots: [{t_s: -1, v_mps: 0.2}]}}}",
       "world.train.speed.knots[0].t_s", "seconds"},
      // knot times that do not increase
      {"world: {train: {speed: {knots: [{t_s: 0, v_mps: 0.2}, {t_s: 0, v_mps: 0.1}]}}}",
       "world.train.speed.knots[1].t_s", "increase strictly"},
      {"world: {train: {speed: {knots: [{t_s: 2, v_mps: 0.2}, {t_s: 1, v_mps: 0.1}]}}}",
       "world.train.speed.knots[1].t_s", "increase strictly"},
      {"world: {train: {speed: {knots: [{t_s: 1, v_mps: 0.2}, {t_s: 1.00000001, v_mps: 0.1}]}}}",
       "world.train.speed.knots[1].t_s", "ticks"},  // the same tick after rounding
      // unknown and duplicate keys
      {"world: {track: {radius: 0.15}}", "world.track.radius", "unknown key"},
      {"world: {trian: {}}", "world.trian", "unknown key"},
      {"world: {X_WS: {quat: [1, 0, 0, 0]}}", "world.X_WS.quat", "unknown key"},
      {"world: {train: {speed: {profile: ramp}}}", "world.train.speed.profile", "unknown key"},
      {"world: {train: {speed: {knots: [{t: 0, v_mps: 0.2}]}}}", "world.train.speed.knots[0].t",
       "unknown key"},
      {"world:\n  track:\n    radius_m: 0.1\n    radius_m: 0.2\n", "world.track.radius_m",
       "duplicate key"},
      {"world: {}\nworld: {}\n", "world", "duplicate key"},
  };
  for (const BadCase& c : cases) {
    SCOPED_TRACE(c.yaml);
    const fs::path f = write(c.yaml);
    try {
      load_world_params(f);
      ADD_FAILURE() << "no error";
    } catch (const core::Error& e) {
      EXPECT_EQ(e.source(), f.string());
      EXPECT_EQ(e.field(), c.key) << e.what();
      EXPECT_NE(e.expected().find(c.expected), std::string::npos) << e.what();
      // The one line a CLI prints names both.
      const std::string line = e.what();
      EXPECT_NE(line.find(f.string()), std::string::npos) << line;
      EXPECT_NE(line.find(c.key), std::string::npos) << line;
    }
  }
}

TEST_F(WorldYaml, UnknownKeyErrorListsTheKeysThatAreKnown) {
  try {
    load_world_params(write("world: {track: {radius: 0.15}}"));
    FAIL() << "no error";
  } catch (const core::Error& e) {
    EXPECT_NE(e.expected().find("radius_m"), std::string::npos) << e.what();
  }
}

TEST_F(WorldYaml, LoadTrackParamsReadsWorldTrackAloneAndIgnoresEverythingElse) {
  // Unknown keys elsewhere (world.tabel, a section `wobble`) would stop load_world_params.
  const fs::path f = write(
      "wobble: 1\nworld:\n  tabel: {x: 1}\n  track:\n    kind: segments\n    closed: false\n"
      "    segments: [{length_m: 0.7}, {length_m: 0.2, curvature_1pm: 0, curvature_end_1pm: 3}]\n");
  const TrackParams t = load_track_params(f);
  EXPECT_EQ(t.kind, TrackKind::kSegments);
  EXPECT_FALSE(t.closed);
  ASSERT_EQ(t.segments.size(), 2u);
  EXPECT_EQ(t.segments[1].curvature_end_1pm, 3.0);
  EXPECT_EQ(load_track_params(write("world: {track: {}}")).radius_m, TrackParams{}.radius_m);

  const std::vector<std::pair<std::string, std::string>> bad = {
      {"cameras: {}\n", "world.track"},  // no world.track at all
      {"world: {table: {}}\n", "world.track"},
      {"world: {track: {radius_m: -1}}\n", "world.track.radius_m"},
      {"world: {track: {kind: segments, segments: [{length_m: 1}]}}\n", "world.track.segments"},
      {"world:\n  track: {}\n  track: {}\n", "world.track"}};
  for (const auto& [yaml, key] : bad) {
    SCOPED_TRACE(yaml);
    const fs::path g = write(yaml, "bad.yml");
    try {
      load_track_params(g);
      ADD_FAILURE() << "no error";
    } catch (const core::Error& e) {
      EXPECT_EQ(e.source(), g.string());
      EXPECT_EQ(e.field(), key) << e.what();
    }
  }
}

}  // namespace
}  // namespace trackgrasp::world
