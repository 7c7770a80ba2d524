# The `trackgrasp` CLI: argument parsing only, one file per subcommand.
file(GLOB srcs CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_executable(trackgrasp ${srcs})
target_link_libraries(trackgrasp PRIVATE trackgrasp::pipe_emu trackgrasp_bench_report CLI11::CLI11
                                         trackgrasp::render trackgrasp::world trackgrasp::control
                                         trackgrasp::tracking trackgrasp::sim
                                         nlohmann_json::nlohmann_json)
trackgrasp_warnings(trackgrasp)
