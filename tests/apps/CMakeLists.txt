add_test(NAME cli COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/cli_test.sh $<TARGET_FILE:tablegrasp> ${PROJECT_SOURCE_DIR}/data)
# A long serial script: started first (ctest runs higher costs first), not left to run alone at the end.
set_tests_properties(cli PROPERTIES COST 1000)
add_test(NAME example_segment_frame COMMAND segment_frame ${PROJECT_SOURCE_DIR}/data/samples/tabletop_0000_depth.png ${PROJECT_SOURCE_DIR}/data/samples/tabletop_0000_camera.json)
set_tests_properties(example_segment_frame PROPERTIES PASS_REGULAR_EXPRESSION "object 1 at")
