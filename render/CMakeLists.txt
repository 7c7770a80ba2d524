trackgrasp_module(render DEPS trackgrasp::core trackgrasp::world
                  PRIVATE_DEPS hwy::hwy PkgConfig::OSMESA PkgConfig::EGL PkgConfig::GL yaml-cpp ${OpenCV_LIBS})
if(TARGET trackgrasp_render)
  target_include_directories(trackgrasp_render PRIVATE ${OpenCV_INCLUDE_DIRS})
endif()
# The SIMD sensor must round as the scalar formula does: no fused multiply-add (sensor_simd.cpp).
if(TARGET trackgrasp_render)
  set_source_files_properties(src/sensor_simd.cpp PROPERTIES COMPILE_OPTIONS -ffp-contract=off)
endif()
