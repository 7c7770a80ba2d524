# sim/: the headless simulations: filter-eval, the closed loop (`trackgrasp sim`, `trackgrasp arm`),
# sweeps.
trackgrasp_module(sim DEPS trackgrasp::core trackgrasp::world trackgrasp::tracking
                  trackgrasp::control trackgrasp::render trackgrasp::pipe_emu trackgrasp::host
                  PRIVATE_DEPS hwy::hwy TBB::tbb nlohmann_json::nlohmann_json ${OpenCV_LIBS})

# The gnuplot scripts in plots/ are part of the project: compiled into the library (so the
# binary needs no install tree to find them) and written beside the data they plot.
file(GLOB plot_scripts CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/plots/*.gp)
set(embedded ${CMAKE_CURRENT_BINARY_DIR}/plot_scripts_embedded.cpp)
add_custom_command(
  OUTPUT ${embedded}
  COMMAND ${CMAKE_COMMAND} -DOUT=${embedded} -DDIR=${CMAKE_CURRENT_SOURCE_DIR}/plots
          -P ${CMAKE_CURRENT_SOURCE_DIR}/embed_plot_scripts.cmake
  DEPENDS ${plot_scripts} ${CMAKE_CURRENT_SOURCE_DIR}/embed_plot_scripts.cmake
  COMMENT "Embedding gnuplot scripts")
target_sources(trackgrasp_sim PRIVATE ${embedded})
target_include_directories(trackgrasp_sim PRIVATE ${OpenCV_INCLUDE_DIRS})

# The built-in scenarios, compiled in so that the files in the repository and what the binary
# runs cannot drift apart: `--scenario default` is scenarios/default.yaml, `--scenario render`
# scenarios/render.yaml (the render-mode loop `trackgrasp bench sim` times, wherever the binary
# runs). Each becomes trackgrasp::sim::detail::SYMBOL (sim/src/scenario.cpp).
function(trackgrasp_embed_scenario name symbol)
  set(in ${PROJECT_SOURCE_DIR}/scenarios/${name}.yaml)
  set(out ${CMAKE_CURRENT_BINARY_DIR}/${name}_scenario_embedded.cpp)
  add_custom_command(
    OUTPUT ${out}
    COMMAND ${CMAKE_COMMAND} -DOUT=${out} -DIN=${in} -DSYMBOL=${symbol}
            -P ${CMAKE_CURRENT_SOURCE_DIR}/embed_text.cmake
    DEPENDS ${in} ${CMAKE_CURRENT_SOURCE_DIR}/embed_text.cmake
    COMMENT "Embedding scenarios/${name}.yaml")
  target_sources(trackgrasp_sim PRIVATE ${out})
endfunction()
trackgrasp_embed_scenario(default kDefaultScenarioYaml)
trackgrasp_embed_scenario(render kRenderScenarioYaml)
