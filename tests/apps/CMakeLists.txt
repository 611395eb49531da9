add_test(NAME cli COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/cli_test.sh $<TARGET_FILE:tablegrasp> ${PROJECT_SOURCE_DIR}/data)
