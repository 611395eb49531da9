# A project outside the tablegrasp tree that uses the installed package, as a robot's software
# would:
#   cmake --install build --prefix P
#   cmake -S examples/consumer -B consumer-build -DCMAKE_PREFIX_PATH=P && cmake --build consumer-build
#   consumer-build/grasp_and_track data/samples/tabletop_0000_depth.png data/samples/tabletop_0000_camera.json
cmake_minimum_required(VERSION 3.20)
project(tablegrasp_consumer LANGUAGES CXX)

find_package(tablegrasp 0.2 REQUIRED)

# Segment a frame, plan grasps, track two frames.
add_executable(grasp_and_track grasp_and_track.cpp)
target_link_libraries(grasp_and_track PRIVATE tablegrasp::pipeline tablegrasp::grasping tablegrasp::tracking
                                              tablegrasp::io)

# The README's C++ example, unchanged, against the installed headers and libraries.
add_executable(segment_frame ${CMAKE_CURRENT_SOURCE_DIR}/../segment_frame.cpp)
target_link_libraries(segment_frame PRIVATE tablegrasp::pipeline tablegrasp::io)
