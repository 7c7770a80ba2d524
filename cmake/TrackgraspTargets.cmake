# Helpers shared by every module's CMakeLists.txt.

# Warnings (and -Werror) apply to project targets only, never to dependencies.
function(trackgrasp_warnings target)
  target_compile_options(${target} PRIVATE -Wall -Wextra -Wpedantic)
  if(TRACKGRASP_WERROR)
    target_compile_options(${target} PRIVATE -Werror)
  endif()
endfunction()

# trackgrasp_module(<name> DEPS <public deps...> [PRIVATE_DEPS <deps...>])
# One library target per module folder: trackgrasp_<name>, alias trackgrasp::<name>,
# public headers under <folder>/include/trackgrasp/<name>/.
function(trackgrasp_module name)
  cmake_parse_arguments(M "" "" "DEPS;PRIVATE_DEPS" ${ARGN})
  file(GLOB srcs CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp)
  if(NOT srcs)
    message(STATUS "trackgrasp: module ${name} has no sources yet; skipped")
    return()
  endif()
  add_library(trackgrasp_${name} ${srcs})
  add_library(trackgrasp::${name} ALIAS trackgrasp_${name})
  set_target_properties(trackgrasp_${name} PROPERTIES EXPORT_NAME ${name}
                                                      OUTPUT_NAME trackgrasp_${name})
  target_include_directories(trackgrasp_${name} PUBLIC
    $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
    $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>
    PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/src)
  target_link_libraries(trackgrasp_${name} PUBLIC ${M_DEPS} PRIVATE ${M_PRIVATE_DEPS})
  trackgrasp_warnings(trackgrasp_${name})
  if(TRACKGRASP_FUZZ)
    # Coverage for libFuzzer without its main(): the test binaries link these libraries too.
    target_compile_options(trackgrasp_${name} PRIVATE -fsanitize=fuzzer-no-link)
  endif()
  set_property(GLOBAL APPEND PROPERTY TRACKGRASP_MODULES trackgrasp_${name})
  install(DIRECTORY ${CMAKE_CURRENT_SOURCE_DIR}/include/ DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
endfunction()
