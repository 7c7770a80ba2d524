trackgrasp_module(pipe_emu DEPS trackgrasp::core
                  PRIVATE_DEPS hwy::hwy TBB::tbb ${OpenCV_LIBS})
target_include_directories(trackgrasp_pipe_emu PRIVATE ${OpenCV_INCLUDE_DIRS})
