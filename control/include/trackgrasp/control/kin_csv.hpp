#pragma once
// Joint and pose files for `trackgrasp kin`, and what its two subcommands do with them.
//
//   joints  header `q1,q2,q3,q4,q5,q6`, radians.
//   poses   header `r11,r12,r13,px,r21,r22,r23,py,r31,r32,r33,pz`: X_ST6 row by row, the
//           rotation R_ST6 and the wrist centre p_ST6 in metres (base at the shoulder, no tool).
//   ik out  header `q1,q2,q3,q4,q5,q6,n_solutions,status`: the in-limits solution nearest the
//           seed row (ik.hpp), how many solutions the pose has (within the limits or not) and
//           the status as ik.hpp's to_string spells it. Where the status has no joints
//           (out of reach, no solution within the limits) q is the seed, so the arm would hold.
//
// Reading is strict: the header exactly as above (a missing or unexpected column is named),
// every cell a finite number (surrounding spaces allowed), a pose's rotation orthonormal and
// right-handed within 1e-5 (printed values carry rounding; it is then replaced by the nearest
// rotation), and as many seed rows as pose rows. Empty lines are skipped. Errors are
// core::Error(file, "line N, field", what was expected). Output is written atomically, so a
// failed run leaves no file.
#include <filesystem>
#include <vector>

#include "trackgrasp/control/ik.hpp"
#include "trackgrasp/control/puma560.hpp"
#include "trackgrasp/core/geometry.hpp"

namespace trackgrasp::control {

std::vector<JointVector> read_joint_csv(const std::filesystem::path& file);
std::vector<core::Pose> read_pose_csv(const std::filesystem::path& file);

void write_pose_csv(const std::filesystem::path& file, const std::vector<core::Pose>& X_ST6);
void write_ik_csv(const std::filesystem::path& file, const std::vector<IkChoice>& choices);

/// `kin fk`: reads the joints, writes puma560_fk of each row. Returns the number of rows.
std::size_t run_kin_fk(const std::filesystem::path& in, const std::filesystem::path& out);

/// `kin ik`: reads poses and seeds (checked before anything is written), writes the choice for
/// each row and returns them (for the caller's summary).
std::vector<IkChoice> run_kin_ik(const std::filesystem::path& poses,
                                 const std::filesystem::path& seeds,
                                 const std::filesystem::path& out);

}  // namespace trackgrasp::control
