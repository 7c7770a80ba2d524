#pragma once
// A `trackgrasp sim` scenario: one YAML file with the sections world:, render:, cameras:,
// control: and sim: (scenarios/default.yaml is the reference; it is compiled in as the
// built-in `default`), plus command-line overrides `--set key=value`.
//
//   sim:
//     mode: model            # model | perfect (render: the full loop, rendered frames → PIPE)
//     duration_s: 30
//     seed: 1                # mixed into every random source (pixel noise, link, sensor)
//     latency_cycles: 15     # capture → centroid, vision cycles
//     lookahead_s: 0.1       # the paper's 100 ms beyond the compensated delays
//     pixel_noise_px: 0.5    # model: σ per image axis of each centroid
//     filter: best           # tracking/filter.hpp names
//     filter_params: {}      # NAME: number, passed to the filter
//     dropouts: []           # [{start_s: 10, duration_s: 0.5, camera: both}]  (0, 1 or both)
//
// The host's horizon (control.trajectory.host_horizon_s) is derived here as
// latency_cycles / 60 + lookahead_s, so a sim scenario may not set it.
//
// Overrides: `key=value` with a dotted key into the document (world.train.s0_m=0.3) and a YAML
// value (0.3, best, [1, 2], {t_s: 0, v_mps: 0.3}); applied before validation, so an override
// is checked exactly as the file is. Short keys: speed=V (a constant train speed: world.train.
// speed.knots = [{t_s: 0, v_mps: V}]), filter=, mode=, seed=, duration=, pixel_noise=.
#include <yaml-cpp/yaml.h>

#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "trackgrasp/render/render_params.hpp"
#include "trackgrasp/sim/arm_run.hpp"

namespace trackgrasp::sim {

struct SimScenario {
  std::string source;  // the file, or "default"
  std::vector<std::string> overrides;
  ArmRunConfig run;             // what the loop runs (world, control, vision, filter, seed, ...)
  render::RenderParams render;  // the renderer (render mode; cameras come from `cameras:`)
  std::string resolved_yaml;    // the document with the overrides applied (for the record)
};

/// What produced a run, for summary.json's "provenance": this binary's version and git commit
/// (core/build_info.hpp), the sha256 of the resolved scenario (resolved_yaml) and the overrides.
struct RunProvenance {
  std::string version, commit, scenario_sha256;
  std::vector<std::string> overrides;
};
RunProvenance provenance_of(const SimScenario& s);

/// `file_or_default`: a scenario file, or the name of a built-in one: "default"
/// (scenarios/default.yaml) or "render" (scenarios/render.yaml), compiled in.
/// Throws core::Error naming the file (or "--set KEY") and the dotted key.
SimScenario load_sim_scenario(const std::string& file_or_default,
                              const std::vector<std::string>& overrides = {});

/// The same for a document already parsed (YAML::Load of a scenario's text; fuzz/ and tests):
/// errors name `file_or_default`, relative paths in it resolve against that file's folder.
SimScenario load_sim_scenario_document(const std::string& file_or_default, YAML::Node document,
                                       const std::vector<std::string>& overrides = {});

/// A named parameter set (scenarios/params/*.yaml, docs/sim.md "Parameter sets"): a file with
/// a scenario's shape holding only the keys it sets. Returns it as KEY=VALUE overrides (dotted
/// keys, each leaf in YAML flow style), in the file's order, to go before the user's --set
/// items (which then win). Throws core::Error(file, key, expected) for an unreadable file, a
/// YAML error, a document that is not a map, or an empty map; the keys themselves are checked
/// where the overrides are applied, as every --set is.
std::vector<std::string> parameter_set_overrides(const std::string& file);

/// The text of the built-in scenario `name` ("default", "render"); nullopt for any other name.
std::optional<std::string_view> builtin_scenario_yaml(const std::string& name);

/// "model", "perfect" (and "render").
std::string_view to_string(HostVision mode);

}  // namespace trackgrasp::sim
