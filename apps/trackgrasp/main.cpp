// trackgrasp — the command-line front end. Subcommands are thin: parse, call a module, report.
// Bad input ends the program with one line on stderr naming the culprit and exit code 2.
#include <algorithm>
#include <cstdio>
#include <exception>
#include <string>

#include "commands.hpp"
#include "trackgrasp/core/build_info.hpp"
#include "trackgrasp/core/error.hpp"

int main(int argc, char** argv) {
  // Named explicitly: CLI11 would otherwise take argv[0] (the binary's path) for Usage lines.
  CLI::App app{
      "trackgrasp — the 1993 Allen et al. hand-eye system (PIPE, tracking, PUMA 560), rebuilt.\n"
      "Example: trackgrasp pipe --csv centroids.csv",
      "trackgrasp"};
  app.require_subcommand(1);
  app.set_version_flag("--version", "trackgrasp " + std::string(trackgrasp::core::version()) +
                                        " (" + std::string(trackgrasp::core::git_commit()) + ")");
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
  trackgrasp::apps::add_export_command(app);
  // CLI11 would report an unknown first word as "A subcommand is required": name it instead.
  const auto known = [&app](const std::string& word) {
    return !app.get_subcommands([&word](CLI::App* s) { return s->check_name(word); }).empty();
  };
  if (argc > 1 && argv[1][0] != '-' && !known(argv[1])) {
    std::fprintf(stderr, "trackgrasp: unknown subcommand '%s' (see trackgrasp --help)\n", argv[1]);
    return 2;
  }
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    // --help and --version are "errors" with exit code 0: CLI11 prints them. Every other parse
    // error (a missing or unknown flag, a value that does not convert) is bad input: one line,
    // exit code 2, like every other bad input.
    if (e.get_exit_code() == static_cast<int>(CLI::ExitCodes::Success)) return app.exit(e);
    std::string help = "trackgrasp";
    for (const CLI::App* sub : app.get_subcommands()) help += " " + sub->get_name();
    std::string what = e.what();
    std::replace(what.begin(), what.end(), '\n', ' ');
    std::fprintf(stderr, "trackgrasp: %s (see %s --help)\n", what.c_str(), help.c_str());
    return 2;
  } catch (const trackgrasp::core::Error& e) {
    std::fprintf(stderr, "trackgrasp: %s\n", e.what());
    return 2;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "trackgrasp: error: %s\n", e.what());
    return 1;
  }
  return 0;
}
