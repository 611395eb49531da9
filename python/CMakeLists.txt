# The Python module `tablegrasp` (pybind11, Debian's pybind11-dev; Python = /usr/bin/python3, whose
# numpy the module uses). Thin: one binding file per core module, no logic of its own. Built into
# build/python/ (PYTHONPATH=build/python), installed into the prefix's dist-packages.
find_package(pybind11 2.10 CONFIG REQUIRED)

pybind11_add_module(tablegrasp_python MODULE
  src/module.cpp src/convert.cpp src/core.cpp src/io.cpp src/pipeline.cpp src/grasping.cpp src/tracking.cpp)
set_target_properties(tablegrasp_python PROPERTIES OUTPUT_NAME tablegrasp LIBRARY_OUTPUT_DIRECTORY
                                                   ${CMAKE_CURRENT_BINARY_DIR} CXX_STANDARD 20)
target_link_libraries(tablegrasp_python PRIVATE tablegrasp_warnings tablegrasp::pipeline tablegrasp::grasping
                                                tablegrasp::tracking tablegrasp::io)
# pybind11 links the module with -flto; GCC's link step then warns that it compiles serially.
if(CMAKE_CXX_COMPILER_ID STREQUAL "GNU")
  target_link_options(tablegrasp_python PRIVATE -flto=auto)
endif()
# The stub file beside the module, for editors and type checkers.
configure_file(tablegrasp.pyi ${CMAKE_CURRENT_BINARY_DIR}/tablegrasp.pyi COPYONLY)

set(TABLEGRASP_PYTHON_INSTALL_DIR
    ${CMAKE_INSTALL_LIBDIR}/python${PYTHON_VERSION_MAJOR}.${PYTHON_VERSION_MINOR}/dist-packages
    CACHE STRING "where cmake --install puts the Python module, relative to the prefix")
install(TARGETS tablegrasp_python LIBRARY DESTINATION ${TABLEGRASP_PYTHON_INSTALL_DIR})
install(FILES tablegrasp.pyi DESTINATION ${TABLEGRASP_PYTHON_INSTALL_DIR})

add_test(NAME python COMMAND ${PYTHON_EXECUTABLE} -m pytest -q -p no:cacheprovider ${CMAKE_CURRENT_SOURCE_DIR}/tests)
set_tests_properties(python PROPERTIES ENVIRONMENT
                                       "PYTHONPATH=${CMAKE_CURRENT_BINARY_DIR};TABLEGRASP_ROOT=${PROJECT_SOURCE_DIR};TABLEGRASP_CLI=$<TARGET_FILE:tablegrasp>"
                                       TIMEOUT 600 RUN_SERIAL ON)  # alone: it times two threads against one
