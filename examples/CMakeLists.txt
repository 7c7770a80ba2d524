# trackgrasp's examples: small programs built against the *installed* package, as a user's
# project would be (find_package(trackgrasp)). The top-level BUILD_EXAMPLES option registers a
# ctest test (tests/install/CMakeLists.txt) that installs the build, configures this folder
# against the prefix, builds it and runs every example. By hand:
#     cmake --install build --prefix /tmp/tg
#     cmake -S examples -B /tmp/tg-examples -DCMAKE_PREFIX_PATH=/tmp/tg && cmake --build /tmp/tg-examples
cmake_minimum_required(VERSION 3.22)
project(trackgrasp_examples LANGUAGES CXX)
set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
find_package(trackgrasp REQUIRED)

add_executable(01_pipe_on_video 01_pipe_on_video.cpp)
target_link_libraries(01_pipe_on_video PRIVATE trackgrasp::pipe_emu)
add_executable(02_track_a_csv 02_track_a_csv.cpp)
target_link_libraries(02_track_a_csv PRIVATE trackgrasp::tracking)
add_executable(03_solve_ik 03_solve_ik.cpp)
target_link_libraries(03_solve_ik PRIVATE trackgrasp::control)
add_executable(04_closed_loop 04_closed_loop.cpp)
target_link_libraries(04_closed_loop PRIVATE trackgrasp::sim)
