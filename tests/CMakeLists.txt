include(GoogleTest)
add_executable(tablegrasp_tests
  core/test_core.cpp
  io/test_io.cpp
  sim/test_sim.cpp
  perception/test_perception.cpp
  tracking/test_tracking.cpp
  grasping/test_grasping.cpp)
target_link_libraries(tablegrasp_tests PRIVATE tablegrasp_warnings tablegrasp_pipeline tablegrasp_grasping tablegrasp_tracking tablegrasp_eval tablegrasp_io tablegrasp_sim_io tablegrasp_sim tablegrasp_viz
                                               GTest::gtest_main)
target_compile_definitions(tablegrasp_tests PRIVATE TABLEGRASP_DATA_DIR="${PROJECT_SOURCE_DIR}/data"
                                                    TABLEGRASP_SHARED_DIR="${PROJECT_SOURCE_DIR}/../shared")
gtest_discover_tests(tablegrasp_tests DISCOVERY_TIMEOUT 60)

add_subdirectory(apps)
