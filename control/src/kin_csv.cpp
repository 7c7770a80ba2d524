// `trackgrasp kin` files (kin_csv.hpp).
#include "trackgrasp/control/kin_csv.hpp"

#include <Eigen/SVD>
#include <algorithm>
#include <array>
#include <charconv>
#include <cmath>
#include <fstream>
#include <span>
#include <string>
#include <string_view>

#include "trackgrasp/core/atomic_file.hpp"
#include "trackgrasp/core/csv.hpp"
#include "trackgrasp/core/error.hpp"

namespace trackgrasp::control {
namespace {

constexpr std::array<std::string_view, 6> kJointColumns = {"q1", "q2", "q3", "q4", "q5", "q6"};
constexpr std::array<std::string_view, 12> kPoseColumns = {"r11", "r12", "r13", "px",  "r21", "r22",
                                                           "r23", "py",  "r31", "r32", "r33", "pz"};
constexpr const char* kIkExtraColumns = ",n_solutions,status";
// Six printed decimals leave |RᵀR − I| up to ~2e-6; anything past 1e-5 is not a rotation.
constexpr double kRotationTol = 1e-5;
constexpr double kExactRotationTol = 1e-14;  // a few ulps: already a rotation

std::string joined(std::span<const std::string_view> cols) {
  std::string s;
  for (const auto c : cols) {
    if (!s.empty()) s += ',';
    s += c;
  }
  return s;
}

// The first difference between the header read and the one expected, as an error.
[[noreturn]] void header_error(const std::string& file, const std::vector<std::string>& got,
                               std::span<const std::string_view> want) {
  const std::string expected = "expected the header " + joined(want);
  for (std::size_t i = 0; i < std::max(got.size(), want.size()); ++i) {
    if (i >= got.size())
      throw core::Error(file, "line 1, " + std::string(want[i]), "missing column; " + expected);
    if (i >= want.size())
      throw core::Error(file, "line 1, " + got[i], "unexpected column; " + expected);
    if (got[i] != want[i]) {
      const bool got_is_wanted = std::find(want.begin(), want.end(), got[i]) != want.end();
      const bool want_is_there = std::find(got.begin(), got.end(), want[i]) != got.end();
      const std::string w(want[i]);
      if (!got_is_wanted)
        throw core::Error(file, "line 1, " + got[i], "unexpected column; " + expected);
      if (!want_is_there) throw core::Error(file, "line 1, " + w, "missing column; " + expected);
      throw core::Error(
          file, "line 1, " + w,
          "column " + std::to_string(i + 1) + " is " + got[i] + ", out of order; " + expected);
    }
  }
  throw core::Error(file, "line 1", expected);  // not reached: the caller saw a difference
}

template <std::size_t N>
struct Row {
  std::array<double, N> v;
  int line;
};

// Reads a CSV of N numeric columns with exactly the header `cols`.
template <std::size_t N>
std::vector<Row<N>> read_numeric_csv(const std::filesystem::path& path,
                                     const std::array<std::string_view, N>& cols) {
  const std::string file = path.string();
  std::ifstream in(path);
  if (!in) throw core::Error(file, "", "cannot open (no such file or not readable)");
  std::string line;
  if (!std::getline(in, line))
    throw core::Error(file, "line 1", "expected the header " + joined(cols));
  if (!line.empty() && line.back() == '\r') line.pop_back();
  if (line.empty()) throw core::Error(file, "line 1", "expected the header " + joined(cols));
  const auto header = core::split_csv_line(line);
  if (!std::equal(header.begin(), header.end(), cols.begin(), cols.end()))
    header_error(file, header, cols);
  std::vector<Row<N>> rows;
  for (int n = 2; std::getline(in, line); ++n) {
    if (!line.empty() && line.back() == '\r') line.pop_back();
    if (line.empty()) continue;
    const std::string at = "line " + std::to_string(n);
    const auto cells = core::split_csv_line(line);
    if (cells.size() < N)
      throw core::Error(file, at + ", " + std::string(cols[cells.size()]),
                        "missing value (expected " + std::to_string(N) + " columns " +
                            joined(cols) + ", got " + std::to_string(cells.size()) + ")");
    if (cells.size() > N)
      throw core::Error(file, at + ", column " + std::to_string(N + 1),
                        "unexpected extra value (expected " + std::to_string(N) + " columns " +
                            joined(cols) + ", got " + std::to_string(cells.size()) + ")");
    Row<N> row;
    row.line = n;
    for (std::size_t k = 0; k < N; ++k)
      row.v[k] = core::parse_csv_number(cells[k], file, at + ", " + std::string(cols[k]));
    rows.push_back(row);
  }
  return rows;
}

}  // namespace

std::vector<JointVector> read_joint_csv(const std::filesystem::path& file) {
  std::vector<JointVector> q;
  for (const auto& row : read_numeric_csv(file, kJointColumns)) q.push_back(row.v);
  return q;
}

std::vector<core::Pose> read_pose_csv(const std::filesystem::path& file) {
  std::vector<core::Pose> poses;
  for (const auto& row : read_numeric_csv(file, kPoseColumns)) {
    core::Mat3 R;
    core::Vec3 p;
    for (int i = 0; i < 3; ++i) {
      for (int j = 0; j < 3; ++j) R(i, j) = row.v[static_cast<std::size_t>(4 * i + j)];
      p[i] = row.v[static_cast<std::size_t>(4 * i + 3)];
    }
    const double err = (R.transpose() * R - core::Mat3::Identity()).cwiseAbs().maxCoeff();
    if (err > kRotationTol || R.determinant() < 0.0)
      throw core::Error(
          file.string(), "line " + std::to_string(row.line) + ", r11..r33",
          "expected an orthonormal right-handed rotation (|RᵀR − I| ≤ 1e-5, det > 0)");
    // The nearest rotation (polar decomposition), so printed rounding does not reach the IK's
    // wrist angles as a non-rigid input. A rotation written at full precision (as `kin fk`
    // writes it) is kept bit for bit.
    if (err > kExactRotationTol) {
      const Eigen::JacobiSVD<core::Mat3> svd(R, Eigen::ComputeFullU | Eigen::ComputeFullV);
      R = svd.matrixU() * svd.matrixV().transpose();
    }
    poses.push_back(core::make_pose(R, p));
  }
  return poses;
}

void write_pose_csv(const std::filesystem::path& file, const std::vector<core::Pose>& X_ST6) {
  core::AtomicFile out(file);
  out.stream() << joined(kPoseColumns) << '\n';
  for (const auto& X : X_ST6) {
    for (int i = 0; i < 3; ++i) {
      for (int j = 0; j < 4; ++j) {
        if (i + j > 0) out.stream() << ',';
        core::write_shortest(out.stream(), X.matrix()(i, j));
      }
    }
    out.stream() << '\n';
  }
  out.commit();
}

void write_ik_csv(const std::filesystem::path& file, const std::vector<IkChoice>& choices) {
  core::AtomicFile out(file);
  out.stream() << joined(kJointColumns) << kIkExtraColumns << '\n';
  for (const auto& c : choices) {
    for (std::size_t i = 0; i < 6; ++i) {
      if (i > 0) out.stream() << ',';
      core::write_shortest(out.stream(), c.q[i]);
    }
    out.stream() << ',' << c.n_solutions << ',' << to_string(c.status) << '\n';
  }
  out.commit();
}

std::size_t run_kin_fk(const std::filesystem::path& in, const std::filesystem::path& out) {
  const auto q = read_joint_csv(in);
  std::vector<core::Pose> X;
  X.reserve(q.size());
  for (const auto& row : q) X.push_back(puma560_fk(row));
  write_pose_csv(out, X);
  return q.size();
}

std::vector<IkChoice> run_kin_ik(const std::filesystem::path& poses,
                                 const std::filesystem::path& seeds,
                                 const std::filesystem::path& out) {
  const auto X = read_pose_csv(poses);
  const auto q0 = read_joint_csv(seeds);
  if (q0.size() != X.size())
    throw core::Error(seeds.string(), "rows",
                      "expected " + std::to_string(X.size()) + " rows, one per row of " +
                          poses.string() + ", got " + std::to_string(q0.size()));
  std::vector<IkChoice> choices;
  choices.reserve(X.size());
  for (std::size_t i = 0; i < X.size(); ++i) choices.push_back(puma560_ik_nearest(X[i], q0[i]));
  write_ik_csv(out, choices);
  return choices;
}

}  // namespace trackgrasp::control
