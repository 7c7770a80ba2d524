# One GoogleTest binary per module folder. Files named *_slow_test.cpp go into a second binary
# labelled "slow"; everything else is labelled "quick" (`ctest -L quick` for a fast subset).
include(GoogleTest)

file(GLOB support_srcs CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/support/*.cpp)
add_library(trackgrasp_test_support STATIC ${support_srcs})
target_include_directories(trackgrasp_test_support PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(trackgrasp_test_support PUBLIC trackgrasp::core GTest::gtest)
trackgrasp_warnings(trackgrasp_test_support)

# The headers nearly every test file includes, precompiled once per test binary: gtest's and
# Eigen's templates were most of each test file's compile time (CI builds the suites twice,
# Release and ASan). Test files must not depend on what these headers leave defined.
function(trackgrasp_test_pch target)
  target_precompile_headers(${target} PRIVATE <gtest/gtest.h> <Eigen/Core> <Eigen/Geometry>
                            <filesystem> <string> <vector>)
endfunction()

function(trackgrasp_module_tests module)
  cmake_parse_arguments(T "" "" "DEPS;INCLUDES" ${ARGN})
  file(GLOB all CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/${module}/*_test.cpp)
  set(quick "")
  set(slow "")
  foreach(f ${all})
    if(f MATCHES "_slow_test\\.cpp$")
      list(APPEND slow ${f})
    else()
      list(APPEND quick ${f})
    endif()
  endforeach()
  foreach(kind quick slow)
    if(${kind})
      set(exe ${module}_${kind}_tests)
      add_executable(${exe} ${${kind}})
      target_link_libraries(${exe} PRIVATE trackgrasp_test_support ${T_DEPS} GTest::gtest_main)
      target_include_directories(${exe} PRIVATE ${T_INCLUDES})
      trackgrasp_test_pch(${exe})
      # Inputs that once crashed a fuzz target (fuzz/regressions/<target>/): each module's tests
      # feed them to the reader again.
      target_compile_definitions(${exe} PRIVATE
                                 TRACKGRASP_FUZZ_REGRESSIONS="${PROJECT_SOURCE_DIR}/fuzz/regressions")
      trackgrasp_warnings(${exe})
      # One label per test: gtest_discover_tests (CMake 3.25) splits a list-valued property into
      # separate arguments, so "quick;core" would not survive. Select a module with -R instead.
      gtest_discover_tests(${exe} PROPERTIES LABELS ${kind} DISCOVERY_TIMEOUT 60)
    endif()
  endforeach()
endfunction()

trackgrasp_module_tests(core DEPS trackgrasp::core opencv_core opencv_imgproc opencv_imgcodecs opencv_calib3d)
# pipe_emu tests may reach the private backend headers (src/) to test schedules directly.
trackgrasp_module_tests(pipe_emu DEPS trackgrasp::pipe_emu hwy::hwy TBB::tbb ${OpenCV_LIBS}
                        trackgrasp_alloc_counter INCLUDES ${CMAKE_SOURCE_DIR}/pipe_emu/src)
trackgrasp_module_tests(bench DEPS trackgrasp_bench_report)
# The host (DESIGN §10) sees what a real host sees: its target's whole link closure holds no
# world and no render. Checked here, at configure time, and the closure printed (the link line).
function(trackgrasp_link_closure target out)
  set(seen "")
  set(todo ${target})
  while(todo)
    list(POP_FRONT todo t)
    if(NOT TARGET ${t} OR t IN_LIST seen)
      continue()
    endif()
    list(APPEND seen ${t})
    get_target_property(aliased ${t} ALIASED_TARGET)
    if(aliased)
      list(APPEND todo ${aliased})
    endif()
    foreach(prop LINK_LIBRARIES INTERFACE_LINK_LIBRARIES)
      get_target_property(libs ${t} ${prop})
      if(libs)
        foreach(l ${libs})
          string(REGEX REPLACE "^\\$<LINK_ONLY:(.*)>$" "\\1" l "${l}")
          list(APPEND todo ${l})
        endforeach()
      endif()
    endforeach()
  endwhile()
  set(${out} ${seen} PARENT_SCOPE)
endfunction()
if(TARGET trackgrasp_host)
  trackgrasp_link_closure(trackgrasp_host host_closure)
  list(FILTER host_closure INCLUDE REGEX "^trackgrasp")
  message(STATUS "trackgrasp: the host target links ${host_closure}")
  foreach(forbidden trackgrasp_world trackgrasp_render trackgrasp_sim)
    if(forbidden IN_LIST host_closure)
      message(FATAL_ERROR "trackgrasp: host links ${forbidden} (DESIGN §10 forbids it)")
    endif()
  endforeach()
  trackgrasp_module_tests(host DEPS trackgrasp::host trackgrasp_alloc_counter)
endif()
foreach(m world control tracking render sim)
  if(TARGET trackgrasp_${m})
    trackgrasp_module_tests(${m} DEPS trackgrasp::${m} trackgrasp::world trackgrasp::control ${OpenCV_LIBS}
                            trackgrasp_alloc_counter INCLUDES ${CMAKE_SOURCE_DIR}/${m}/src)
  endif()
endforeach()

# The trajectory generator's threaded tests alone, for the ThreadSanitizer build of .ci/run
# (issue 5): the same two files as in control_quick_tests, so TSan builds two test files rather
# than the whole control suite. Not built by default, not registered with ctest.
if(TARGET trackgrasp_control)
  add_executable(control_thread_tests EXCLUDE_FROM_ALL
                 ${CMAKE_CURRENT_SOURCE_DIR}/control/trajectory_generator_test.cpp
                 ${CMAKE_CURRENT_SOURCE_DIR}/control/serial_link_test.cpp)
  target_link_libraries(control_thread_tests PRIVATE trackgrasp_test_support trackgrasp::control
                                                     trackgrasp::world trackgrasp_alloc_counter
                                                     GTest::gtest_main)
  target_include_directories(control_thread_tests PRIVATE ${CMAKE_SOURCE_DIR}/control/src)
  target_compile_definitions(control_thread_tests PRIVATE
                             TRACKGRASP_FUZZ_REGRESSIONS="${PROJECT_SOURCE_DIR}/fuzz/regressions")
  trackgrasp_warnings(control_thread_tests)
endif()

file(GLOB cli_tests CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/apps/*_test.cpp)
if(cli_tests)
  add_executable(apps_tests ${cli_tests})
  target_link_libraries(apps_tests PRIVATE trackgrasp_test_support trackgrasp::pipe_emu trackgrasp::tracking ${OpenCV_LIBS}
                                           GTest::gtest_main)
  target_compile_definitions(apps_tests PRIVATE TRACKGRASP_CLI="$<TARGET_FILE:trackgrasp>"
                                               TRACKGRASP_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  trackgrasp_warnings(apps_tests)
  trackgrasp_test_pch(apps_tests)
  add_dependencies(apps_tests trackgrasp)
  gtest_discover_tests(apps_tests PROPERTIES LABELS quick DISCOVERY_TIMEOUT 60)
endif()

# Interop (issue 25): what the CLI writes, read back by independent tools. The URDF with
# urdfdom and KDL (Debian's liburdfdom-dev and libkdl-parser-dev, installed by scripts/setup.sh;
# kdl_parser's pkg-config file wants ROS's pluginlib, so the libraries are found one by one).
find_library(TRACKGRASP_KDL_PARSER_LIB kdl_parser)
find_library(TRACKGRASP_OROCOS_KDL_LIB orocos-kdl)
find_library(TRACKGRASP_URDFDOM_MODEL_LIB urdfdom_model)
find_path(TRACKGRASP_KDL_PARSER_INCLUDE kdl_parser/kdl_parser.hpp)
if(TRACKGRASP_KDL_PARSER_LIB AND TRACKGRASP_OROCOS_KDL_LIB AND TRACKGRASP_URDFDOM_MODEL_LIB
   AND TRACKGRASP_KDL_PARSER_INCLUDE)
  add_executable(interop_tests interop/urdf_kdl_test.cpp)
  target_link_libraries(interop_tests PRIVATE trackgrasp_test_support trackgrasp::sim trackgrasp::control
                        ${TRACKGRASP_KDL_PARSER_LIB} ${TRACKGRASP_OROCOS_KDL_LIB}
                        ${TRACKGRASP_URDFDOM_MODEL_LIB} GTest::gtest_main)
  target_compile_definitions(interop_tests PRIVATE TRACKGRASP_CLI="$<TARGET_FILE:trackgrasp>")
  add_dependencies(interop_tests trackgrasp)
  gtest_discover_tests(interop_tests PROPERTIES LABELS quick DISCOVERY_TIMEOUT 60)
else()
  message(STATUS "trackgrasp: urdfdom / KDL not found: interop_tests (the URDF read back by KDL) "
                 "not built; scripts/setup.sh installs liburdfdom-dev libkdl-parser-dev")
endif()

# A real single-node Slurm (munged, slurmctld, slurmd started and stopped by the script): a
# job array of a sweep and its merge (issue 24). Exit 77 (skipped) without the Slurm packages.
add_test(NAME slurm.sweep_array_and_merge_on_a_real_slurm
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/slurm/slurm_sweep_test.sh $<TARGET_FILE:trackgrasp>)
set_tests_properties(slurm.sweep_array_and_merge_on_a_real_slurm
                     PROPERTIES LABELS slow TIMEOUT 300 SKIP_RETURN_CODE 77)

add_subdirectory(install)
