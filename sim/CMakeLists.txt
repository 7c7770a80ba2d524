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

# The built-in default scenario (`--scenario default`) is scenarios/default.yaml, compiled in so
# that the file in the repository and the default the binary runs cannot drift apart.
set(default_scenario ${PROJECT_SOURCE_DIR}/scenarios/default.yaml)
set(embedded_scenario ${CMAKE_CURRENT_BINARY_DIR}/default_scenario_embedded.cpp)
add_custom_command(
  OUTPUT ${embedded_scenario}
  COMMAND ${CMAKE_COMMAND} -DOUT=${embedded_scenario} -DIN=${default_scenario}
          -DSYMBOL=kDefaultScenarioYaml -P ${CMAKE_CURRENT_SOURCE_DIR}/embed_text.cmake
  DEPENDS ${default_scenario} ${CMAKE_CURRENT_SOURCE_DIR}/embed_text.cmake
  COMMENT "Embedding scenarios/default.yaml")
target_sources(trackgrasp_sim PRIVATE ${embedded_scenario})
# ... and so is the committed render scenario (`--scenario render`, scenarios/render.yaml): the
# render-mode loop `trackgrasp bench sim` times, wherever the binary runs.
set(render_scenario ${PROJECT_SOURCE_DIR}/scenarios/render.yaml)
set(embedded_render ${CMAKE_CURRENT_BINARY_DIR}/render_scenario_embedded.cpp)
add_custom_command(
  OUTPUT ${embedded_render}
  COMMAND ${CMAKE_COMMAND} -DOUT=${embedded_render} -DIN=${render_scenario}
          -DSYMBOL=kRenderScenarioYaml -P ${CMAKE_CURRENT_SOURCE_DIR}/embed_text.cmake
  DEPENDS ${render_scenario} ${CMAKE_CURRENT_SOURCE_DIR}/embed_text.cmake
  COMMENT "Embedding scenarios/render.yaml")
target_sources(trackgrasp_sim PRIVATE ${embedded_render})
