# One target per module; each links only what it needs, so a wrong-way include fails to build.
# core <- perception <- pipeline; io, sim and viz depend on core only.
function(tablegrasp_module name)
  cmake_parse_arguments(ARG "" "" "SOURCES;PUBLIC;PRIVATE" ${ARGN})
  add_library(tablegrasp_${name} STATIC ${ARG_SOURCES})
  target_include_directories(tablegrasp_${name} PUBLIC ${PROJECT_SOURCE_DIR}/cpp)
  target_link_libraries(tablegrasp_${name} PUBLIC ${ARG_PUBLIC} PRIVATE tablegrasp_warnings ${ARG_PRIVATE})
endfunction()

tablegrasp_module(core
  SOURCES core/types.cpp core/camera.cpp core/depth_image.cpp core/organized_cloud.cpp
  PUBLIC Eigen3::Eigen)

tablegrasp_module(io
  SOURCES io/png.cpp io/pcd.cpp io/camera_file.cpp io/params_file.cpp io/json_util.cpp io/json_file.cpp
  PUBLIC tablegrasp_core nlohmann_json::nlohmann_json  # json_file.hpp hands JSON documents to the tools
  PRIVATE PNG::PNG yaml-cpp)

tablegrasp_module(sim
  SOURCES sim/shapes.cpp sim/render.cpp sim/generator.cpp sim/sequence.cpp
  PUBLIC tablegrasp_core)

# Ground-truth files: io for the sim module's types.
tablegrasp_module(sim_io
  SOURCES io/truth_file.cpp
  PUBLIC tablegrasp_sim tablegrasp_io
  PRIVATE nlohmann_json::nlohmann_json yaml-cpp)

tablegrasp_module(viz
  SOURCES viz/picture.cpp
  PUBLIC tablegrasp_core)

tablegrasp_module(perception
  SOURCES perception/normals.cpp perception/plane.cpp perception/support_plane.cpp perception/clustering.cpp
          perception/objects.cpp
  PUBLIC tablegrasp_core)

tablegrasp_module(pipeline
  SOURCES pipeline/pipeline.cpp
  PUBLIC tablegrasp_perception)

tablegrasp_module(eval
  SOURCES eval/segmentation_score.cpp eval/mot_score.cpp eval/grasp_check.cpp
  PUBLIC tablegrasp_core tablegrasp_sim tablegrasp_grasping
  PRIVATE tablegrasp_tracking)

tablegrasp_module(tracking
  SOURCES tracking/hungarian.cpp tracking/tracker.cpp
  PUBLIC tablegrasp_core)

tablegrasp_module(grasping
  SOURCES grasping/robot_model.cpp grasping/obstacle_map.cpp grasping/grasp_planner.cpp
  PUBLIC tablegrasp_pipeline
  PRIVATE nanoflann::nanoflann)
