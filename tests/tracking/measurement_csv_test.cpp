// Measurement CSVs (tracking/measurement_csv.hpp): what read_measurement_csv accepts, the
// bounds it checks before storing anything, and the inputs fuzz/fuzz_measurement_csv found.
#include "trackgrasp/tracking/measurement_csv.hpp"

#include <gtest/gtest.h>

#include <fstream>
#include <sstream>
#include <string>

#include "support/test_support.hpp"
#include "trackgrasp/core/error.hpp"
#include "trackgrasp/tracking/filter.hpp"

namespace trackgrasp::tracking {
namespace {

std::vector<TimedMeasurement> read_text(const std::string& text,
                                        std::size_t max_rows = kMaxMeasurementRows) {
  std::istringstream in(text);
  return read_measurement_csv(in, "meas.csv", max_rows);
}

// The error read_text throws: its field ("line N, ..."), or "accepted" when there is none.
std::string refusal(const std::string& text, std::size_t max_rows = kMaxMeasurementRows) {
  try {
    read_text(text, max_rows);
  } catch (const core::Error& e) {
    EXPECT_EQ(e.source(), "meas.csv");
    return e.field();
  }
  return "accepted";
}

TEST(MeasurementCsv, RowsWithAndWithoutAMeasurementAreReadInOrder) {
  const auto rows = read_text("t_s,x_m,y_m,z_m\r\n0,1,2,3\r\n\r\n0.5,,,\n0.5, 4 ,5,6\n");
  ASSERT_EQ(rows.size(), 3u);
  EXPECT_EQ(rows[0].t, 0);
  ASSERT_TRUE(rows[0].p_W.has_value());
  EXPECT_EQ(*rows[0].p_W, core::Vec3(1, 2, 3));
  EXPECT_FALSE(rows[1].p_W.has_value());
  EXPECT_EQ(rows[1].t, core::seconds_to_ticks(0.5));
  EXPECT_EQ(rows[2].p_W->x(), 4.0);
}

TEST(MeasurementCsv, BadRowsAreErrorsNamingTheLine) {
  EXPECT_EQ(refusal(""), "line 1");
  EXPECT_EQ(refusal("t,x,y,z\n"), "line 1");
  EXPECT_EQ(refusal("t_s,x_m,y_m,z_m\n0,1,2\n"), "line 2");
  EXPECT_EQ(refusal("t_s,x_m,y_m,z_m\n0,1,,3\n"), "line 2");
  EXPECT_EQ(refusal("t_s,x_m,y_m,z_m\n1,1,2,3\n0,1,2,3\n"), "line 3, t_s");
  EXPECT_EQ(refusal("t_s,x_m,y_m,z_m\nnan,1,2,3\n"), "line 2, t_s");
  EXPECT_EQ(refusal("t_s,x_m,y_m,z_m\n1e8,1,2,3\n"), "line 2, t_s");
  EXPECT_EQ(refusal("t_s,x_m,y_m,z_m\n0,1,inf,3\n"), "line 2, y_m");
}

// Bounded sizes: a line is refused once it passes kMaxMeasurementLineBytes (a file with no
// newline is not read into one string of its whole size), and the rows stop at the bound.
TEST(MeasurementCsv, LineLengthAndRowCountAreBoundedWhileReading) {
  const std::string header = "t_s,x_m,y_m,z_m\n";
  EXPECT_EQ(refusal(std::string(kMaxMeasurementLineBytes + 1, 'x')), "line 1");
  EXPECT_EQ(refusal(header + "0,1,2," + std::string(kMaxMeasurementLineBytes, '3') + "\n"),
            "line 2");
  std::string ok = header;
  for (int i = 0; i < 5; ++i) ok += std::to_string(i) + ",1,2,3\n";
  EXPECT_EQ(read_text(ok, 5).size(), 5u);
  EXPECT_EQ(refusal(ok + "9,1,2,3\n", 5), "line 7");
}

TEST(MeasurementCsv, FileAndStreamReadersAgree) {
  const auto dir = testing::make_scratch_dir("measurement_csv");
  const auto file = dir / "meas.csv";
  std::ofstream(file) << "t_s,x_m,y_m,z_m\n0,1,2,3\n0.1,,,\n";
  const auto a = read_measurement_csv(file);
  const auto b = read_text(testing::read_file_bytes(file));
  ASSERT_EQ(a.size(), b.size());
  for (std::size_t i = 0; i < a.size(); ++i) {
    EXPECT_EQ(a[i].t, b[i].t);
    EXPECT_EQ(a[i].p_W, b[i].p_W);
  }
  EXPECT_THROW(read_measurement_csv(dir), core::Error);  // a folder
  EXPECT_THROW(read_measurement_csv(dir / "absent.csv"), core::Error);
  std::filesystem::remove_all(dir);
}

// fuzz/regressions/fuzz_measurement_csv/: hostile inputs kept for the reader and the fuzz target
// (scripts/sanitize.sh replays them under ASan/UBSan before fuzzing). A file named accepted_*
// must be read, with rows in time order and finite positions, and must run through a filter
// as `trackgrasp filter` does; refused_* must end in core::Error naming a line.
TEST(MeasurementCsv, EveryFuzzRegressionInputEndsInAnErrorOrValidRows) {
  const auto inputs = testing::fuzz_regression_inputs("fuzz_measurement_csv");
  ASSERT_GE(inputs.size(), 10u) << "fuzz/regressions/fuzz_measurement_csv/ holds the inputs";
  int accepted = 0, refused = 0;
  for (const auto& file : inputs) {
    SCOPED_TRACE(file.string());
    const std::string name = file.filename().string();
    const bool expect_accept = name.rfind("accepted_", 0) == 0;
    ASSERT_TRUE(expect_accept || name.rfind("refused_", 0) == 0) << "name it accepted_ or refused_";
    try {
      const auto rows = read_text(testing::read_file_bytes(file));
      EXPECT_TRUE(expect_accept) << "read " << rows.size() << " rows";
      EXPECT_FALSE(rows.empty());
      auto filter = make_filter("cv", {});
      for (std::size_t i = 0; i < rows.size(); ++i) {
        if (i > 0) {
          EXPECT_GE(rows[i].t, rows[i - 1].t);
        }
        if (rows[i].p_W) {
          EXPECT_TRUE(rows[i].p_W->allFinite());
        }
        filter->update(rows[i].t, rows[i].p_W);
        (void)filter->predict(rows[i].t + core::seconds_to_ticks(0.35));
      }
      ++accepted;
    } catch (const core::Error& e) {
      EXPECT_FALSE(expect_accept) << e.what();
      EXPECT_EQ(e.field().rfind("line ", 0), 0u) << e.what();
      ++refused;
    }
  }
  EXPECT_GT(accepted, 0);
  EXPECT_GT(refused, 0);
}

}  // namespace
}  // namespace trackgrasp::tracking
