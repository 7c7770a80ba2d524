# Eigen (geometry.hpp) and yaml-cpp (yaml_reader.hpp) are part of core's public face; OpenCV's FileStorage reads the rig files.
trackgrasp_module(core DEPS Eigen3::Eigen yaml-cpp PRIVATE_DEPS opencv_core opencv_imgproc opencv_imgcodecs opencv_calib3d)
target_include_directories(trackgrasp_core PRIVATE ${OpenCV_INCLUDE_DIRS})
