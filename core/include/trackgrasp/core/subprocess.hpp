#pragma once
// Running a helper program (gnuplot) without a shell: an argument vector handed to
// posix_spawnp, so no file name or scenario string can inject a command.
#include <filesystem>
#include <string>
#include <vector>

namespace trackgrasp::core {

/// True when `name` is an executable file in one of $PATH's directories.
bool program_on_path(const std::string& name);

/// Runs argv[0] (looked up on $PATH) with argv, in `cwd` (empty: the current directory), its
/// stdout and stderr discarded; waits for it. The exit status, or −1 when it could not start
/// or did not exit normally.
int run_program(const std::vector<std::string>& argv, const std::filesystem::path& cwd = {});

}  // namespace trackgrasp::core
