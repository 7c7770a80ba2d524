# The PIPE benchmark (DESIGN §9).
#  - trackgrasp_bench_report: the workloads, the OpenCV peer, the Halide peer (when Halide is
#    found) and the report behind `trackgrasp bench pipe` (the CLI links it).
#  - pipe_bench (BUILD_BENCHMARKS): the same workloads under Google Benchmark, plus the
#    allocs_per_cycle counter that shows the emulator's step() does not allocate.
add_library(trackgrasp_bench_report STATIC bound_probe.cpp machine_info.cpp opencv_peer.cpp pipe_report.cpp
                                           pipe_workloads.cpp render_report.cpp sim_report.cpp)
# Headers are included as "bench/<name>.hpp".
target_include_directories(trackgrasp_bench_report PUBLIC $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}>)
target_link_libraries(trackgrasp_bench_report
  PUBLIC trackgrasp::pipe_emu ${OpenCV_LIBS}
  PRIVATE hwy::hwy TBB::tbb nlohmann_json::nlohmann_json trackgrasp::render trackgrasp::world
          trackgrasp::control trackgrasp::sim)
target_compile_definitions(trackgrasp_bench_report PRIVATE TRACKGRASP_VERSION="${PROJECT_VERSION}")
trackgrasp_warnings(trackgrasp_bench_report)
# The Halide peer, when Halide was found (top-level CMakeLists.txt): TRACKGRASP_HAVE_HALIDE says
# to the workloads and the tests whether bench/halide_peer.cpp is in.
if(Halide_FOUND)
  target_sources(trackgrasp_bench_report PRIVATE halide_peer.cpp)
  target_link_libraries(trackgrasp_bench_report PRIVATE Halide::Halide)
  target_compile_definitions(trackgrasp_bench_report PUBLIC TRACKGRASP_HAVE_HALIDE=1
                             PRIVATE TRACKGRASP_HALIDE_VERSION="${Halide_VERSION}")
else()
  target_compile_definitions(trackgrasp_bench_report PUBLIC TRACKGRASP_HAVE_HALIDE=0)
endif()

# Counting replacements of the global operator new, for the allocs_per_* counters and for the
# tests that show a hot path does not allocate (tests/CMakeLists.txt links it there too).
add_library(trackgrasp_alloc_counter OBJECT alloc_counter.cpp)
target_include_directories(trackgrasp_alloc_counter PUBLIC ${PROJECT_SOURCE_DIR})
trackgrasp_warnings(trackgrasp_alloc_counter)

if(BUILD_BENCHMARKS)
  add_executable(pipe_bench pipe_bench.cpp)
  target_link_libraries(pipe_bench PRIVATE trackgrasp_alloc_counter trackgrasp_bench_report
                                           benchmark::benchmark)
  trackgrasp_warnings(pipe_bench)
  # The tracking filters: one update + one predict per iteration (target ≤ 2 µs).
  add_executable(filter_bench filter_bench.cpp)
  target_link_libraries(filter_bench PRIVATE trackgrasp_alloc_counter trackgrasp::tracking
                                             benchmark::benchmark)
  trackgrasp_warnings(filter_bench)
  # The arm's trajectory tick: transform equation + IK + nearest choice (target ≤ 5 µs).
  add_executable(control_bench control_bench.cpp)
  target_link_libraries(control_bench PRIVATE trackgrasp_alloc_counter trackgrasp::control
                                              benchmark::benchmark)
  trackgrasp_warnings(control_bench)
endif()
