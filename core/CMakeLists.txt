# Eigen (geometry.hpp) and yaml-cpp (yaml_reader.hpp) are part of core's public face; OpenCV's FileStorage reads the rig files.
# zstd compresses the MCAP writer's chunks.
trackgrasp_module(core DEPS Eigen3::Eigen yaml-cpp PRIVATE_DEPS OpenSSL::Crypto PkgConfig::ZSTD opencv_core opencv_imgproc opencv_imgcodecs opencv_calib3d)
target_include_directories(trackgrasp_core PRIVATE ${OpenCV_INCLUDE_DIRS})

# The version and git commit compiled in (core/build_info.hpp): regenerated at every build, the
# file replaced only when its text changes.
set(TRACKGRASP_BUILD_INFO ${CMAKE_BINARY_DIR}/generated/build_info.cpp)
add_custom_target(trackgrasp_build_info
  COMMAND ${CMAKE_COMMAND} -DSRC=${PROJECT_SOURCE_DIR} -DOUT=${TRACKGRASP_BUILD_INFO}
          -DVERSION=${PROJECT_VERSION} -P ${PROJECT_SOURCE_DIR}/cmake/BuildInfo.cmake
  BYPRODUCTS ${TRACKGRASP_BUILD_INFO}
  COMMENT "trackgrasp: build info (version, git commit)")
target_sources(trackgrasp_core PRIVATE ${TRACKGRASP_BUILD_INFO})
add_dependencies(trackgrasp_core trackgrasp_build_info)
