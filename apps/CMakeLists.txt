add_executable(tablegrasp main.cpp common.cpp cmd_synth.cpp cmd_info.cpp)
target_link_libraries(tablegrasp PRIVATE tablegrasp_warnings tablegrasp_io tablegrasp_sim_io tablegrasp_sim tablegrasp_viz
                                         CLI11::CLI11)
