// Example 3: the PUMA 560's inverse kinematics. For the joint angles given (default: the
// toolbox's nominal pose qn = 0, 45°, 180°, 0, 45°, 0) it computes the wrist pose by forward
// kinematics, then every IK solution of that pose with its arm / elbow / wrist branch, whether
// it lies within the joint limits, and the forward kinematics of each against the pose.
//
//     03_solve_ik 0.3 1.0 -3.7 0 -0.47 -1.45
#include <cstdio>
#include <cstdlib>
#include <trackgrasp/control/ik.hpp>
#include <trackgrasp/control/puma560.hpp>

int main(int argc, char** argv) {
  using namespace trackgrasp;
  control::JointVector q = control::kPuma560Qn;
  if (argc == 7) {
    for (int i = 0; i < 6; ++i) q[static_cast<std::size_t>(i)] = std::atof(argv[i + 1]);
  } else if (argc != 1) {
    std::fprintf(stderr, "usage: 03_solve_ik [q1 q2 q3 q4 q5 q6]  (radians)\n");
    return 2;
  }
  const core::Pose X_ST6 = control::puma560_fk(q);
  const control::IkSolutions all = control::puma560_ik(X_ST6, q);
  std::printf("pose: p_ST6 = (%.4f, %.4f, %.4f) m; %d solutions (%s)\n", X_ST6.translation().x(),
              X_ST6.translation().y(), X_ST6.translation().z(), all.count,
              std::string(control::to_string(all.status)).c_str());
  double worst_m = 0.0;
  for (const control::IkSolution& s : all.view()) {
    const core::Pose X = control::puma560_fk(s.q);
    const double err =
        (X.translation() - X_ST6.translation()).norm() + (X.linear() - X_ST6.linear()).norm();
    worst_m = std::max(worst_m, err);
    std::printf("  %-5s %-4s %-6s q = [%7.3f %7.3f %7.3f %7.3f %7.3f %7.3f] %s  fk error %.1e\n",
                std::string(control::to_string(s.arm)).c_str(),
                std::string(control::to_string(s.elbow)).c_str(),
                std::string(control::to_string(s.wrist)).c_str(), s.q[0], s.q[1], s.q[2], s.q[3],
                s.q[4], s.q[5], s.within_limits() ? "in limits " : "OUT OF LIMITS", err);
  }
  const control::IkChoice pick = control::puma560_select_nearest(all, q);
  std::printf("nearest to the given q: solution %d\n", pick.index);
  return all.count > 0 && worst_m < 1e-9 ? 0 : 1;
}
