#pragma once
// The fixture of the CLI tests that read input files and write into an output folder: a
// scratch folder with input files written on demand, an empty `out/` beside them, and the
// check every bad-input case shares (one stderr line naming the culprit, exit ≠ 0, nothing
// written).
#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include "support/test_support.hpp"

namespace trackgrasp::testing {

class CliFileTest : public ::testing::Test {
 protected:
  explicit CliFileTest(std::string name) : name_(std::move(name)) {}
  void SetUp() override {
    dir_ = make_scratch_dir(name_);
    out_ = (dir_ / "out").string();
    std::filesystem::create_directories(out_);
  }
  void TearDown() override { std::filesystem::remove_all(dir_); }
  /// Writes `text` to `name` in the scratch folder; returns its path.
  std::string write(const std::string& name, const std::string& text) {
    const auto p = dir_ / name;
    std::ofstream(p) << text;
    return p.string();
  }
  /// Runs `argv`; expects exit ≠ 0, one stderr line naming `culprit`, and `out/` still empty.
  void expect_clean_failure_of(const std::vector<std::string>& argv, const std::string& culprit) {
    const auto r = run_command(argv);
    SCOPED_TRACE(r.err);
    EXPECT_NE(r.exit_code, 0);
    EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1);
    EXPECT_NE(r.err.find(culprit), std::string::npos) << "the error should name " << culprit;
    EXPECT_TRUE(std::filesystem::is_empty(out_)) << "a failed run left output behind";
  }
  std::string name_;
  std::filesystem::path dir_;
  std::string out_;
};

}  // namespace trackgrasp::testing
