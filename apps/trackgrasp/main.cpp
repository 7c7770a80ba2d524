// trackgrasp — the command-line front end. Subcommands are thin: parse, call a module, report.
// Bad input ends the program with one line on stderr naming the culprit and exit code 2.
#include <cstdio>
#include <exception>

#include "commands.hpp"
#include "trackgrasp/core/error.hpp"

int main(int argc, char** argv) {
  CLI::App app{
      "trackgrasp — the 1993 Allen et al. hand-eye system (PIPE, tracking, PUMA 560), rebuilt.\n"
      "Example: trackgrasp pipe --csv centroids.csv"};
  app.require_subcommand(1);
  app.set_version_flag("--version", "trackgrasp 0.1.0");
  trackgrasp::apps::add_pipe_command(app);
  trackgrasp::apps::add_bench_command(app);
  trackgrasp::apps::add_render_command(app);
  trackgrasp::apps::add_calibrate_command(app);
  trackgrasp::apps::add_filter_command(app);
  trackgrasp::apps::add_kin_command(app);
  trackgrasp::apps::add_filter_eval_command(app);
  trackgrasp::apps::add_arm_command(app);
  trackgrasp::apps::add_sim_command(app);
  trackgrasp::apps::add_sweep_commands(app);
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e);
  } catch (const trackgrasp::core::Error& e) {
    std::fprintf(stderr, "trackgrasp: %s\n", e.what());
    return 2;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "trackgrasp: error: %s\n", e.what());
    return 1;
  }
  return 0;
}
