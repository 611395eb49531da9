# One test executable per module, linking only that module's library (and sim, whose generated
# scenes with truth are the fixtures; it depends on core only), so a module that calls into a
# module above it fails to link. tests/system runs the modules together against the truth.
include(GoogleTest)
# The reference clustering in the perception tests; pinned to nanoflann's 1.4 API
# (nanoflann::SearchParams, std::pair results), 1.5 renamed both.
find_package(nanoflann 1.4 REQUIRED)
if(nanoflann_VERSION VERSION_GREATER_EQUAL 1.5)
  message(FATAL_ERROR "the tests use nanoflann's 1.4 API; found nanoflann ${nanoflann_VERSION}")
endif()

function(tablegrasp_test name)
  cmake_parse_arguments(ARG "" "" "SOURCES;LIBRARIES" ${ARGN})
  add_executable(tablegrasp_${name}_tests ${ARG_SOURCES})
  target_include_directories(tablegrasp_${name}_tests PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
  target_link_libraries(tablegrasp_${name}_tests PRIVATE tablegrasp_warnings ${ARG_LIBRARIES} GTest::gtest_main)
  target_compile_definitions(tablegrasp_${name}_tests PRIVATE TABLEGRASP_DATA_DIR="${PROJECT_SOURCE_DIR}/data"
                                                              TABLEGRASP_SHARED_DIR="${PROJECT_SOURCE_DIR}/../shared")
  gtest_discover_tests(tablegrasp_${name}_tests DISCOVERY_TIMEOUT 60)
endfunction()

tablegrasp_test(core SOURCES core/test_core.cpp LIBRARIES tablegrasp::core)
tablegrasp_test(sim SOURCES sim/test_sim.cpp LIBRARIES tablegrasp::sim)
tablegrasp_test(io SOURCES io/test_io.cpp LIBRARIES tablegrasp::io tablegrasp::sim_io)
tablegrasp_test(perception SOURCES perception/test_perception.cpp LIBRARIES tablegrasp::perception tablegrasp::sim
                                                                              nanoflann::nanoflann)
tablegrasp_test(grasping SOURCES grasping/test_grasping.cpp LIBRARIES tablegrasp::grasping tablegrasp::sim)
tablegrasp_test(pipeline SOURCES pipeline/test_pipeline.cpp LIBRARIES tablegrasp::pipeline tablegrasp::sim)
tablegrasp_test(tracking SOURCES tracking/test_tracking.cpp LIBRARIES tablegrasp::tracking tablegrasp::sim)
tablegrasp_test(system
  SOURCES system/test_segmentation_truth.cpp system/test_grasping_truth.cpp system/test_tracking_truth.cpp
          system/test_limits.cpp
  LIBRARIES tablegrasp::eval tablegrasp::pipeline tablegrasp::tracking tablegrasp::io tablegrasp::sim)
# Its own executable: it replaces the global allocator to count allocations.
tablegrasp_test(steady_state SOURCES system/test_steady_state.cpp
                LIBRARIES tablegrasp::pipeline tablegrasp::tracking tablegrasp::sim)
# Grasps executed in MuJoCo, when the physics module is built.
if(TARGET tablegrasp_physics)
  tablegrasp_test(physics SOURCES physics/test_physics.cpp
                  LIBRARIES tablegrasp::physics tablegrasp::pipeline tablegrasp::eval tablegrasp::sim)
endif()

add_subdirectory(apps)

# The installed package, from an unrelated project (examples/consumer) and through pkg-config.
add_test(NAME package COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/package/package_test.sh ${CMAKE_BINARY_DIR}
                              ${PROJECT_SOURCE_DIR})
set_tests_properties(package PROPERTIES TIMEOUT 600 COST 1000)

# The sources are formatted with the root's .clang-format.
add_test(NAME format COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/format_test.sh ${PROJECT_SOURCE_DIR})
