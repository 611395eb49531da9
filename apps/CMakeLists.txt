add_executable(tablegrasp main.cpp common.cpp pictures.cpp cmd_synth.cpp cmd_info.cpp cmd_segment.cpp
                          cmd_bench.cpp
                          cmd_params.cpp cmd_track.cpp cmd_plan.cpp cmd_grasp_eval.cpp cmd_sim_grasp.cpp protocol.cpp report.cpp)
# Header-only CLI11 dominates each subcommand's compile time: unity batches of eight sources compile
# it once per batch (two batches, one per core).
set_target_properties(tablegrasp PROPERTIES UNITY_BUILD ON UNITY_BUILD_BATCH_SIZE 8)
target_link_libraries(tablegrasp PRIVATE tablegrasp_warnings tablegrasp::pipeline tablegrasp::grasping tablegrasp::tracking
                                         tablegrasp::eval tablegrasp::result_io tablegrasp::sim_io tablegrasp::viz CLI11::CLI11)
# `tablegrasp sim-grasp` executes grasps in MuJoCo (tablegrasp::physics); without it it says so.
if(TARGET tablegrasp_physics)
  find_package(nlohmann_json 3 REQUIRED)
  target_link_libraries(tablegrasp PRIVATE tablegrasp::physics nlohmann_json::nlohmann_json)
  target_compile_definitions(tablegrasp PRIVATE TABLEGRASP_WITH_MUJOCO)
endif()
# `tablegrasp to-bag` writes bags with the ROS part's bag writer (ros/); without ROS it says so.
target_sources(tablegrasp PRIVATE cmd_to_bag.cpp)
if(TARGET tablegrasp_ros)
  target_link_libraries(tablegrasp PRIVATE tablegrasp_ros)
  target_compile_definitions(tablegrasp PRIVATE TABLEGRASP_WITH_ROS)
endif()
