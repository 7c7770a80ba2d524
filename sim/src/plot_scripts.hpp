#pragma once
// Private: the gnuplot scripts of sim/plots/, compiled in (CMakeLists.txt), and running them.
#include <filesystem>
#include <string>
#include <string_view>
#include <vector>

namespace trackgrasp::sim::detail {

struct PlotScript {
  std::string_view name;  // file name without ".gp"
  std::string_view text;
};
const std::vector<PlotScript>& plot_scripts();

/// The text of script `name`; throws std::logic_error for a name not in sim/plots/.
std::string_view plot_script(std::string_view name);

/// True when a `gnuplot` executable is on the PATH (checked once).
bool gnuplot_available();

/// Writes `dir/<name>.gp` and runs gnuplot on it (no shell: core/subprocess.hpp) with `variables`
/// ("a='x'; b=1") plus outfile set to a temporary name, renamed to `png` on success. Returns false
/// (and leaves no PNG) when gnuplot is missing or fails; the script stays so the user can rerun it.
bool run_plot(std::string_view name, const std::filesystem::path& dir, const std::string& variables,
              const std::filesystem::path& png);

}  // namespace trackgrasp::sim::detail
