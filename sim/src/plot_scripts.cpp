// Running the embedded gnuplot scripts (plot_scripts.hpp).
#include "plot_scripts.hpp"

#include <unistd.h>

#include <stdexcept>
#include <system_error>

#include "trackgrasp/core/atomic_file.hpp"
#include "trackgrasp/core/subprocess.hpp"

namespace trackgrasp::sim::detail {
std::string_view plot_script(std::string_view name) {
  for (const auto& s : plot_scripts())
    if (s.name == name) return s.text;
  throw std::logic_error("no gnuplot script named " + std::string(name));
}

bool gnuplot_available() {
  static const bool available = core::program_on_path("gnuplot");
  return available;
}

bool run_plot(std::string_view name, const std::filesystem::path& dir, const std::string& variables,
              const std::filesystem::path& png) {
  const std::filesystem::path script = dir / (std::string(name) + ".gp");
  {
    core::AtomicFile out(script);
    out.stream() << plot_script(name);
    out.commit();
  }
  if (!gnuplot_available()) return false;
  const std::filesystem::path tmp = png.string() + ".tmp." + std::to_string(::getpid());
  // gnuplot runs in `dir`, so the output is named by its file name alone: the directory is
  // the user's (--out) and may hold any character — a quote in it would end the string in
  // this -e expression and let the rest run as gnuplot commands (gnuplot has `system`).
  // Only names made here reach the expression (the callers put `png` in `dir`).
  const std::string vars = variables + "; outfile='" + tmp.filename().string() + "'";
  // No shell: an argument vector, run in `dir` (the script names its data files relatively).
  const bool ok =
      core::run_program({"gnuplot", "-e", vars, script.filename().string()}, dir) == 0 &&
      std::filesystem::exists(tmp);
  std::error_code ec;
  if (ok) {
    std::filesystem::rename(tmp, png, ec);
    return !ec;
  }
  std::filesystem::remove(tmp, ec);
  return false;
}

}  // namespace trackgrasp::sim::detail
