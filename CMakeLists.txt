# trackgrasp — top level: options, dependencies (find_package only), modules.
cmake_minimum_required(VERSION 3.22)
project(trackgrasp VERSION 0.1.0 LANGUAGES CXX)

option(BUILD_TESTING "Build the GoogleTest suites" ON)
option(BUILD_BENCHMARKS "Build the Google Benchmark binaries" ON)
option(BUILD_EXAMPLES "Build examples/ against the installed package and run them (a ctest test)" ON)
option(TRACKGRASP_WERROR "Warnings as errors on project targets" ON)
# A sanitizer for every target of this build (e.g. thread: .ci/run builds the trajectory
# generator's tests with it in build-tsan). Empty: none.
set(TRACKGRASP_SANITIZE "" CACHE STRING "Sanitizer for all targets: thread, address, undefined or empty")
# -g1 (line tables only, after the build type's -g) is all a sanitizer report needs for file:line
# stacks; full debug info made the sanitizer builds' objects 5x larger and their compile about
# 22 % slower (CI time, docs/reliability.md).
if(TRACKGRASP_SANITIZE)
  add_compile_options(-fsanitize=${TRACKGRASP_SANITIZE} -g1 -fno-omit-frame-pointer)
  add_link_options(-fsanitize=${TRACKGRASP_SANITIZE})
endif()
# libFuzzer targets (fuzz/): clang only. The project's libraries get the coverage
# instrumentation libFuzzer needs (-fsanitize=fuzzer-no-link, trackgrasp_module); the fuzz
# binaries link libFuzzer's main. scripts/sanitize.sh builds them together with the test
# suites under ASan + UBSan (-DTRACKGRASP_SANITIZE=address,undefined).
option(TRACKGRASP_FUZZ "Build the libFuzzer targets in fuzz/ (needs clang)" OFF)
if(TRACKGRASP_FUZZ AND NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
  message(FATAL_ERROR "TRACKGRASP_FUZZ=ON needs clang (libFuzzer), but the C++ compiler is "
                      "${CMAKE_CXX_COMPILER_ID} ${CMAKE_CXX_COMPILER_VERSION}. Configure with "
                      "-DCMAKE_CXX_COMPILER=clang++ (see scripts/sanitize.sh).")
endif()

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_POSITION_INDEPENDENT_CODE ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

include(GNUInstallDirs)
include(cmake/TrackgraspTargets.cmake)

# Every dependency is a Debian 12 package; nothing is downloaded at build time.
find_package(hwy REQUIRED)
find_package(TBB REQUIRED)
find_package(OpenCV REQUIRED COMPONENTS core imgproc imgcodecs videoio calib3d highgui)
find_package(CLI11 REQUIRED)
find_package(nlohmann_json REQUIRED)
find_package(Threads REQUIRED)
find_package(Eigen3 REQUIRED NO_MODULE)
find_package(yaml-cpp REQUIRED)
find_package(OpenSSL REQUIRED COMPONENTS Crypto)
find_package(PkgConfig REQUIRED)
pkg_check_modules(OSMESA REQUIRED IMPORTED_TARGET osmesa)
pkg_check_modules(EGL REQUIRED IMPORTED_TARGET egl)
pkg_check_modules(GL REQUIRED IMPORTED_TARGET gl)
pkg_check_modules(ZSTD REQUIRED IMPORTED_TARGET libzstd)  # MCAP chunks (core/mcap_writer.hpp)
# Optional: the Halide peer of the PIPE benchmark (bench/halide_peer.hpp), Debian's
# libhalide14-0-dev. Without it the benchmark says the peer was not built.
option(TRACKGRASP_WITH_HALIDE "Build the Halide peer of the PIPE benchmark when Halide is found" ON)
if(TRACKGRASP_WITH_HALIDE)
  # Debian's HalideConfig loads LLVMConfig, whose checks compile C: the C language must be on.
  enable_language(C)
  find_package(Halide QUIET)
endif()
if(Halide_FOUND)
  message(STATUS "trackgrasp: Halide ${Halide_VERSION} found: the PIPE benchmark has a Halide peer")
else()
  message(STATUS "trackgrasp: Halide not found (or TRACKGRASP_WITH_HALIDE=OFF): no Halide peer")
endif()

add_subdirectory(core)
add_subdirectory(world)
add_subdirectory(control)
add_subdirectory(tracking)
add_subdirectory(pipe_emu)
add_subdirectory(render)
add_subdirectory(host)
add_subdirectory(sim)
if(BUILD_BENCHMARKS)
  find_package(benchmark REQUIRED)
endif()
add_subdirectory(bench)
add_subdirectory(apps/trackgrasp)
if(TRACKGRASP_FUZZ)
  add_subdirectory(fuzz)
endif()

if(BUILD_TESTING)
  enable_testing()
  find_package(GTest REQUIRED)
  add_subdirectory(tests)
endif()

include(cmake/TrackgraspInstall.cmake)
