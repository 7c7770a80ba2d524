trackgrasp_module(render DEPS trackgrasp::core trackgrasp::world
                  PRIVATE_DEPS PkgConfig::OSMESA PkgConfig::EGL PkgConfig::GL yaml-cpp ${OpenCV_LIBS})
if(TARGET trackgrasp_render)
  target_include_directories(trackgrasp_render PRIVATE ${OpenCV_INCLUDE_DIRS})
endif()
