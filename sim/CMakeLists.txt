# sim/: the headless simulations: filter-eval, the arm loop (`trackgrasp arm`); the full
# closed loop of DESIGN §3 next.
trackgrasp_module(sim DEPS trackgrasp::core trackgrasp::world trackgrasp::tracking
                  trackgrasp::control trackgrasp::render trackgrasp::pipe_emu
                  PRIVATE_DEPS TBB::tbb nlohmann_json::nlohmann_json)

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
