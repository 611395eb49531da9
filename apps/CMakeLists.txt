add_executable(tablegrasp main.cpp common.cpp result_json.cpp pictures.cpp cmd_synth.cpp cmd_info.cpp cmd_segment.cpp
                          cmd_bench.cpp
                          cmd_params.cpp cmd_track.cpp cmd_plan.cpp cmd_grasp_eval.cpp report.cpp)
target_link_libraries(tablegrasp PRIVATE tablegrasp_warnings tablegrasp_pipeline tablegrasp_grasping tablegrasp_tracking tablegrasp_eval tablegrasp_io
                                         tablegrasp_sim_io tablegrasp_sim tablegrasp_viz CLI11::CLI11
                                         nlohmann_json::nlohmann_json)
