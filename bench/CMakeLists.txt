# The PIPE benchmark (DESIGN §9).
#  - trackgrasp_bench_report: the workloads, the OpenCV peer and the report behind
#    `trackgrasp bench pipe` (the CLI links it).
#  - pipe_bench (BUILD_BENCHMARKS): the same workloads under Google Benchmark, plus the
#    allocs_per_cycle counter that shows the emulator's step() does not allocate.
add_library(trackgrasp_bench_report STATIC machine_info.cpp opencv_peer.cpp pipe_report.cpp
                                           pipe_workloads.cpp render_report.cpp)
# Headers are included as "bench/<name>.hpp".
target_include_directories(trackgrasp_bench_report PUBLIC $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}>)
target_link_libraries(trackgrasp_bench_report
  PUBLIC trackgrasp::pipe_emu ${OpenCV_LIBS}
  PRIVATE TBB::tbb nlohmann_json::nlohmann_json trackgrasp::render trackgrasp::world
          trackgrasp::control)
target_compile_definitions(trackgrasp_bench_report PRIVATE TRACKGRASP_VERSION="${PROJECT_VERSION}")
trackgrasp_warnings(trackgrasp_bench_report)

if(BUILD_BENCHMARKS)
  add_executable(pipe_bench pipe_bench.cpp)
  target_link_libraries(pipe_bench PRIVATE trackgrasp_bench_report benchmark::benchmark)
  trackgrasp_warnings(pipe_bench)
endif()
