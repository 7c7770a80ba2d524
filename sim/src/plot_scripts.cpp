// Running the embedded gnuplot scripts (plot_scripts.hpp).
#include "plot_scripts.hpp"

#include <unistd.h>

#include <cstdlib>
#include <stdexcept>
#include <system_error>

#include "trackgrasp/core/atomic_file.hpp"

namespace trackgrasp::sim::detail {
namespace {

/// Single-quoted for the shell: ' becomes '\''.
std::string shell_quote(const std::string& s) {
  std::string q = "'";
  for (const char c : s) q += (c == '\'') ? std::string("'\\''") : std::string(1, c);
  return q + "'";
}

}  // namespace

std::string_view plot_script(std::string_view name) {
  for (const auto& s : plot_scripts())
    if (s.name == name) return s.text;
  throw std::logic_error("no gnuplot script named " + std::string(name));
}

bool gnuplot_available() {
  static const bool available = std::system("command -v gnuplot >/dev/null 2>&1") == 0;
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
  const std::string vars = variables + "; outfile='" + tmp.string() + "'";
  const std::string cmd = "cd " + shell_quote(dir.string()) + " && gnuplot -e " +
                          shell_quote(vars) + " " + shell_quote(script.filename().string()) +
                          " >/dev/null 2>&1";
  const bool ok = std::system(cmd.c_str()) == 0 && std::filesystem::exists(tmp);
  std::error_code ec;
  if (ok) {
    std::filesystem::rename(tmp, png, ec);
    return !ec;
  }
  std::filesystem::remove(tmp, ec);
  return false;
}

}  // namespace trackgrasp::sim::detail
