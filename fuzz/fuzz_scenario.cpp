// Scenario YAML (every section reader of `trackgrasp sim` / `trackgrasp render`): the bytes are
// parsed as YAML in memory and handed to the readers as core::YamlReader's in-memory document,
// exactly what a scenario file or a --set override reaches. A YAML syntax error
// (YAML::ParserException, which YamlReader::load turns into core::Error for a file) and
// core::Error are the only acceptable outcomes of bad input; anything else escaping — another
// exception type, a crash, a sanitizer report — is a bug.
#include <yaml-cpp/yaml.h>

#include <cstddef>
#include <cstdint>
#include <string>

#include "trackgrasp/control/control_config.hpp"
#include "trackgrasp/core/error.hpp"
#include "trackgrasp/core/yaml_reader.hpp"
#include "trackgrasp/render/scenario.hpp"
#include "trackgrasp/sim/scenario.hpp"
#include "trackgrasp/world/world.hpp"

namespace tg = trackgrasp;

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  // A scenario is a few kB; 64 kB keeps every input fast without hiding a parser path.
  if (size > 65536) return 0;
  const std::string text(reinterpret_cast<const char*>(data), size);
  YAML::Node doc;
  try {
    doc = YAML::Load(text);
  } catch (const YAML::ParserException&) {
    return 0;  // not YAML: the file reader reports it as core::Error
  }
  // A path in a folder that does not exist: a relative cameras.rig_file resolves to nothing.
  const std::string source = "/nonexistent-fuzz-dir/scenario.yaml";
  try {
    (void)tg::sim::load_sim_scenario_document(source, doc);
  } catch (const tg::core::Error&) {
  }
  try {
    const tg::core::YamlReader reader(source, doc);
    try {
      const tg::world::WorldParams world = tg::world::load_world_params(reader);
      const tg::render::RenderParams render = tg::render::load_render_params(reader);
      (void)tg::render::load_rig(reader, world, render);
    } catch (const tg::core::Error&) {
    }
    (void)tg::control::load_control_params(reader);
  } catch (const tg::core::Error&) {
  }
  return 0;
}
