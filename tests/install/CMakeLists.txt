# Installs the project into a scratch prefix and builds a tiny consumer against it with
# find_package(trackgrasp) — the proof that the exported package config works.
add_test(NAME install.consumer_builds_against_installed_tree
         COMMAND ${CMAKE_COMMAND}
                 -DBUILD_DIR=${CMAKE_BINARY_DIR}
                 -DCONSUMER_SOURCE=${CMAKE_CURRENT_SOURCE_DIR}/consumer
                 -DWORK_DIR=${CMAKE_CURRENT_BINARY_DIR}/install_check
                 -P ${CMAKE_CURRENT_SOURCE_DIR}/check_install.cmake)
set_tests_properties(install.consumer_builds_against_installed_tree PROPERTIES LABELS slow TIMEOUT 600)

# examples/ built against the installed tree and run (BUILD_EXAMPLES; examples/CMakeLists.txt).
if(BUILD_EXAMPLES)
  add_test(NAME install.examples_build_and_run_against_installed_tree
           COMMAND ${CMAKE_COMMAND}
                   -DBUILD_DIR=${CMAKE_BINARY_DIR}
                   -DEXAMPLES_SOURCE=${PROJECT_SOURCE_DIR}/examples
                   -DWORK_DIR=${CMAKE_CURRENT_BINARY_DIR}/examples_check
                   -P ${CMAKE_CURRENT_SOURCE_DIR}/check_examples.cmake)
  set_tests_properties(install.examples_build_and_run_against_installed_tree
                       PROPERTIES LABELS slow TIMEOUT 900)
endif()
