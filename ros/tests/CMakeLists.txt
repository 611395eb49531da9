# The node against a real roscore (its own port and ROS_HOME, started and stopped by the tests),
# replayed bags and the CLI's answers on the same frames.
# rospy 1.15 calls the deprecated notifyAll() hundreds of times: those warnings are not ours.
add_test(NAME ros COMMAND ${PYTHON_EXECUTABLE} -m pytest -q -p no:cacheprovider -W ignore::DeprecationWarning
                          ${CMAKE_CURRENT_SOURCE_DIR})
set_tests_properties(ros PROPERTIES ENVIRONMENT
  "PYTHONPATH=${gen_python};TABLEGRASP_CLI=$<TARGET_FILE:tablegrasp>;TABLEGRASP_NODE=$<TARGET_FILE:tablegrasp_node>;TABLEGRASP_ROOT=${PROJECT_SOURCE_DIR}"
  TIMEOUT 900 RUN_SERIAL ON)  # alone: it plays bags in real time
