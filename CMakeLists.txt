# trackgrasp — top level: options, dependencies (find_package only), modules.
cmake_minimum_required(VERSION 3.22)
project(trackgrasp VERSION 0.1.0 LANGUAGES CXX)

option(BUILD_TESTING "Build the GoogleTest suites" ON)
option(BUILD_BENCHMARKS "Build the Google Benchmark binaries" ON)
option(TRACKGRASP_WERROR "Warnings as errors on project targets" ON)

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
find_package(OpenCV REQUIRED COMPONENTS core imgproc imgcodecs videoio)
find_package(CLI11 REQUIRED)
find_package(nlohmann_json REQUIRED)
find_package(Threads REQUIRED)

add_subdirectory(core)
add_subdirectory(pipe_emu)
if(BUILD_BENCHMARKS)
  find_package(benchmark REQUIRED)
endif()
add_subdirectory(bench)
add_subdirectory(apps/trackgrasp)

if(BUILD_TESTING)
  enable_testing()
  find_package(GTest REQUIRED)
  add_subdirectory(tests)
endif()

include(cmake/TrackgraspInstall.cmake)
