#include "test_support.hpp"

#include <fcntl.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <atomic>
#include <chrono>
#include <csignal>
#include <cstdlib>
#include <fstream>
#include <sstream>
#include <thread>

namespace trackgrasp::testing {

core::StereoRig sample_rig() {
  core::StereoRig rig;
  core::PinholeCamera c0;
  c0.width = 640;
  c0.height = 480;
  c0.fx = 533.301436371651;
  c0.fy = 533.364941094973;
  c0.cx = 342.126991458760;
  c0.cy = 234.044826861909;
  c0.dist = {-0.2809399042703903, 0.02909778932046276, 0.001119151225447380, -5.494215615104199e-05,
             0.1521200802925852};
  c0.X_WC =
      core::make_pose(Eigen::AngleAxisd(0.3, core::Vec3(1, 2, 3).normalized()).toRotationMatrix(),
                      core::Vec3(0.1, -0.7, 1.3));
  core::PinholeCamera c1 = c0;
  c1.fx = 538.4;
  c1.fy = 537.9;
  c1.cx = 328.3;
  c1.cy = 248.8;
  c1.dist = {-0.29, 0.15, -7e-4, 6e-4, -0.075};
  c1.X_WC =
      c0.X_WC * core::make_pose(
                    Eigen::AngleAxisd(-0.2, core::Vec3(0, 1, 0.1).normalized()).toRotationMatrix(),
                    core::Vec3(0.95, 0.02, 0.1));
  rig.cameras = {c0, c1};
  return rig;
}

void randomize_intrinsics(std::mt19937& rng, core::PinholeCamera& c, bool distorted, double fx_lo,
                          double fx_span) {
  std::uniform_real_distribution<double> u(0.0, 1.0);
  c.width = 640;
  c.height = 480;
  c.fx = fx_lo + fx_span * u(rng);
  c.fy = c.fx * (0.9 + 0.2 * u(rng));
  c.cx = 300 + 40 * u(rng);
  c.cy = 220 + 40 * u(rng);
  if (distorted)
    c.dist = {-0.3 + 0.6 * u(rng), -0.1 + 0.2 * u(rng), -0.005 + 0.01 * u(rng),
              -0.005 + 0.01 * u(rng), -0.05 + 0.1 * u(rng)};
}

std::optional<std::filesystem::path> test_data_dir() {
  const char* v = std::getenv("TRACKGRASP_TEST_DATA");
  if (v == nullptr || *v == '\0') return std::nullopt;
  return std::filesystem::absolute(v);
}

CommandResult run_command(const std::vector<std::string>& argv) {
  return run_command_then_signal(argv, -1.0, 0);
}

CommandResult run_command_then_signal(const std::vector<std::string>& argv, double after_s,
                                      int signal) {
  // stdout and stderr go to temporary files: simple, and no pipe can fill up and block. The
  // program is looked up on the PATH when argv[0] has no slash (posix_spawnp).
  const auto dir = make_scratch_dir("cmd");
  const std::string out_path = (dir / "out").string(), err_path = (dir / "err").string();
  posix_spawn_file_actions_t actions;
  posix_spawn_file_actions_init(&actions);
  posix_spawn_file_actions_addopen(&actions, 1, out_path.c_str(), O_WRONLY | O_CREAT | O_TRUNC,
                                   0644);
  posix_spawn_file_actions_addopen(&actions, 2, err_path.c_str(), O_WRONLY | O_CREAT | O_TRUNC,
                                   0644);
  std::vector<char*> args;
  for (const auto& a : argv) args.push_back(const_cast<char*>(a.c_str()));
  args.push_back(nullptr);
  CommandResult r;
  pid_t pid = 0;
  if (posix_spawnp(&pid, args[0], &actions, nullptr, args.data(), environ) == 0) {
    int status = 0;
    if (after_s >= 0.0) {
      const auto deadline = std::chrono::steady_clock::now() +
                            std::chrono::microseconds(static_cast<long long>(after_s * 1e6));
      while (waitpid(pid, &status, WNOHANG) == 0) {
        if (std::chrono::steady_clock::now() >= deadline) {
          ::kill(pid, signal);
          waitpid(pid, &status, 0);
          break;
        }
        std::this_thread::sleep_for(std::chrono::milliseconds(5));
      }
    } else {
      waitpid(pid, &status, 0);
    }
    r.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
  }
  posix_spawn_file_actions_destroy(&actions);
  const auto read = [](const std::string& p) {
    std::ifstream in(p);
    std::stringstream ss;
    ss << in.rdbuf();
    return ss.str();
  };
  r.out = read(out_path);
  r.err = read(err_path);
  std::filesystem::remove_all(dir);
  return r;
}

std::filesystem::path make_scratch_dir(const std::string& name) {
  static std::atomic<int> counter{0};
  const auto dir =
      std::filesystem::temp_directory_path() / ("trackgrasp_test_" + std::to_string(::getpid()) +
                                                "_" + std::to_string(counter++) + "_" + name);
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  return dir;
}

std::string missing_test_data_reason(const std::string& file) {
  return "TRACKGRASP_TEST_DATA is not set: this test needs the sample data (" + file +
         "); CI sets it to ../shared/data";
}

}  // namespace trackgrasp::testing
