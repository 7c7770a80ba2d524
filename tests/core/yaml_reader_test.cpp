// core/yaml_reader.hpp: the strict scenario reader every section uses.
#include "trackgrasp/core/yaml_reader.hpp"

#include <gtest/gtest.h>

#include <fstream>
#include <string>

#include "support/test_support.hpp"
#include "trackgrasp/core/error.hpp"

namespace trackgrasp::core {
namespace {

TEST(YamlReader, NearestKeyIsTheClosestByEditDistanceOrNone) {
  const std::vector<std::string> known = {"period_s", "baud", "latency_s"};
  EXPECT_EQ(nearest_key("perod_s", known), "period_s");
  EXPECT_EQ(nearest_key("baudd", known), "baud");
  EXPECT_EQ(nearest_key("colour", known), "");
}

TEST(YamlReader, UnknownKeyNamesTheNearestValidOneAndSectionsAreFound) {
  const auto dir = testing::make_scratch_dir("yaml_reader");
  const auto file = dir / "s.yml";
  std::ofstream(file) << "control:\n  link: {baud: 9600, latncy_s: 0.001}\nother: 1\n";
  const YamlReader r(file);
  const YAML::Node root = r.load();
  EXPECT_FALSE(r.section(root, "absent").IsDefined());
  const YamlFields c = r.mapping(r.section(root, "control"), "control", {"link"});
  try {
    r.mapping(c.at("link"), "control.link", {"baud", "latency_s", "jitter_s"});
    FAIL() << "no error";
  } catch (const Error& e) {
    EXPECT_EQ(e.field(), "control.link.latncy_s");
    EXPECT_NE(std::string(e.what()).find("did you mean 'latency_s'"), std::string::npos)
        << e.what();
    EXPECT_EQ(e.source(), file.string());
  }
  const YamlFields link = r.mapping(c.at("link"), "control.link", {"baud", "latncy_s"});
  double baud = 0;
  r.in_range(link, "control.link", "baud", 300, 1e6, baud);
  EXPECT_EQ(baud, 9600);
  EXPECT_THROW(r.in_range(link, "control.link", "baud", 1e4, 1e6, baud), Error);
  std::filesystem::remove_all(dir);
}

TEST(YamlReader, ANamedChoiceTakesItsNamesAndAliasesAndListsThemWhenWrong) {
  const YamlReader r("s.yml", YAML::Load("{a: edges, b: true, c: sideways, d: [1]}"));
  const YAML::Node root = r.load();
  enum class Mask { kOff, kFull, kEdges };
  const auto mask = [&](const char* k) {
    return r.one_of<Mask>(root[k], std::string("v.") + k,
                          {{"off", Mask::kOff},
                           {"full", Mask::kFull},
                           {"edges", Mask::kEdges},
                           {"true", Mask::kFull}});
  };
  EXPECT_EQ(mask("a"), Mask::kEdges);
  EXPECT_EQ(mask("b"), Mask::kFull);  // an alias
  try {
    mask("c");
    FAIL() << "no error";
  } catch (const Error& e) {
    EXPECT_EQ(e.source(), "s.yml");
    EXPECT_EQ(e.field(), "v.c");
    EXPECT_NE(std::string(e.what()).find("one of off, full, edges, true, got 'sideways'"),
              std::string::npos)
        << e.what();
  }
  EXPECT_THROW(mask("d"), Error);  // not text
}

TEST(YamlReader, MissingFileAndBrokenYamlAreErrorsNamingTheFile) {
  EXPECT_THROW(YamlReader("/nonexistent/x.yml").load(), Error);
  const auto dir = testing::make_scratch_dir("yaml_reader_bad");
  std::ofstream(dir / "b.yml") << "a: [1, 2\n";
  try {
    YamlReader(dir / "b.yml").load();
    FAIL();
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("not valid YAML at line"), std::string::npos);
  }
  std::filesystem::remove_all(dir);
}

TEST(YamlReader, AFileBeyondTheSizeBoundIsAnErrorBeforeItIsParsed) {
  const auto dir = testing::make_scratch_dir("yaml_reader_big");
  {
    std::ofstream f(dir / "big.yml");
    f << "# ";
    f << std::string(kMaxYamlFileBytes, 'x') << "\n";
  }
  try {
    YamlReader(dir / "big.yml").load();
    ADD_FAILURE() << "accepted";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("at most"), std::string::npos) << e.what();
  }
  std::filesystem::remove_all(dir);
}

}  // namespace
}  // namespace trackgrasp::core
