# The ROS 1 node (Debian's ROS packages), its messages (tablegrasp_msgs) and the bag writer behind
# `tablegrasp to-bag`. Built when ROS is present; the node is C++17: Debian's ROS message headers do
# not compile as C++20 with g++ 12. It links the core's C++17-clean public headers.
find_package(PkgConfig REQUIRED)
find_package(nlohmann_json 3 REQUIRED)  # the parameter server's tree as JSON for the library's reader
pkg_check_modules(ROS IMPORTED_TARGET roscpp tf2_ros message_filters roscpp_serialization)
find_library(ROSBAG_STORAGE_LIBRARY rosbag_storage)
find_program(GENCPP gen_cpp.py PATHS /usr/lib/gencpp NO_DEFAULT_PATH)
find_program(GENMSG_PY genmsg_py.py PATHS /usr/lib/genpy NO_DEFAULT_PATH)
find_program(GENSRV_PY gensrv_py.py PATHS /usr/lib/genpy NO_DEFAULT_PATH)
if(NOT ROS_FOUND OR NOT ROSBAG_STORAGE_LIBRARY OR NOT GENCPP OR NOT GENMSG_PY OR NOT GENSRV_PY)
  message(STATUS "ROS 1 not found (scripts/setup installs it): the ROS node and `tablegrasp to-bag` are not built")
  return()
endif()
if(NOT PYTHON_EXECUTABLE)
  set(PYTHON_EXECUTABLE /usr/bin/python3)
endif()

# ---- tablegrasp_msgs: C++ headers (gencpp) and Python modules (genpy), without catkin ----------
set(msg_dir ${CMAKE_CURRENT_SOURCE_DIR}/tablegrasp_msgs/msg)
set(srv_dir ${CMAKE_CURRENT_SOURCE_DIR}/tablegrasp_msgs/srv)
set(msg_names Table Object RejectedStructure ObjectArray Track TrackArray NamedPose Grasp ObjectGrasps GraspArray)
set(srv_names PlanGrasps)
set(gen_include ${CMAKE_CURRENT_BINARY_DIR}/include)
set(gen_python ${CMAKE_CURRENT_BINARY_DIR}/python)
set(msg_search -Itablegrasp_msgs:${msg_dir} -Istd_msgs:/usr/share/std_msgs/msg
               -Igeometry_msgs:/usr/share/geometry_msgs/msg)
set(msg_files)
foreach(name IN LISTS msg_names)
  list(APPEND msg_files ${msg_dir}/${name}.msg)
endforeach()
set(generated)
foreach(name IN LISTS msg_names srv_names)
  if(name IN_LIST srv_names)
    set(source ${srv_dir}/${name}.srv)
    set(headers ${gen_include}/tablegrasp_msgs/${name}.h ${gen_include}/tablegrasp_msgs/${name}Request.h
                ${gen_include}/tablegrasp_msgs/${name}Response.h)
    set(python ${gen_python}/tablegrasp_msgs/srv/_${name}.py)
    set(genpy ${GENSRV_PY})
  else()
    set(source ${msg_dir}/${name}.msg)
    set(headers ${gen_include}/tablegrasp_msgs/${name}.h)
    set(python ${gen_python}/tablegrasp_msgs/msg/_${name}.py)
    set(genpy ${GENMSG_PY})
  endif()
  get_filename_component(python_dir ${python} DIRECTORY)
  add_custom_command(OUTPUT ${headers} ${python}
    COMMAND ${PYTHON_EXECUTABLE} ${GENCPP} ${source} ${msg_search} -p tablegrasp_msgs
            -o ${gen_include}/tablegrasp_msgs -e /usr/share/gencpp
    COMMAND ${PYTHON_EXECUTABLE} ${genpy} ${source} ${msg_search} -p tablegrasp_msgs -o ${python_dir}
    DEPENDS ${source} ${msg_files} COMMENT "tablegrasp_msgs: ${name}" VERBATIM)
  list(APPEND generated ${headers} ${python})
endforeach()
# The packages' __init__.py files, once every module is there.
set(init_files ${gen_python}/tablegrasp_msgs/__init__.py ${gen_python}/tablegrasp_msgs/msg/__init__.py
               ${gen_python}/tablegrasp_msgs/srv/__init__.py)
add_custom_command(OUTPUT ${init_files}
  COMMAND ${CMAKE_COMMAND} -E touch ${gen_python}/tablegrasp_msgs/__init__.py
  COMMAND ${PYTHON_EXECUTABLE} ${GENMSG_PY} --initpy -p tablegrasp_msgs -o ${gen_python}/tablegrasp_msgs/msg
  COMMAND ${PYTHON_EXECUTABLE} ${GENSRV_PY} --initpy -p tablegrasp_msgs -o ${gen_python}/tablegrasp_msgs/srv
  DEPENDS ${generated} VERBATIM)
add_custom_target(tablegrasp_msgs_generate DEPENDS ${generated} ${init_files})
add_library(tablegrasp_msgs INTERFACE)
add_dependencies(tablegrasp_msgs tablegrasp_msgs_generate)
target_include_directories(tablegrasp_msgs INTERFACE ${gen_include})
target_link_libraries(tablegrasp_msgs INTERFACE PkgConfig::ROS)

# ---- the bag writer (C++17; its header has no ROS types, so the C++20 CLI can call it) --------
# Debian's rosbag/bag.h pulls in pluginlib through ROS 2's class_loader, rcpputils, rcutils and
# ament_index_cpp: their include folders and libraries come along.
set(rosbag_include_dirs)
foreach(dir pluginlib class_loader rcpputils rcutils ament_index_cpp)
  list(APPEND rosbag_include_dirs /usr/include/${dir})
endforeach()
add_library(tablegrasp_ros STATIC src/sequence_bag.cpp src/ros_convert.cpp)
set_target_properties(tablegrasp_ros PROPERTIES CXX_STANDARD 17 CXX_STANDARD_REQUIRED ON CXX_EXTENSIONS OFF)
target_include_directories(tablegrasp_ros PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/src)
target_include_directories(tablegrasp_ros SYSTEM PRIVATE ${rosbag_include_dirs})
target_link_libraries(tablegrasp_ros
  PUBLIC tablegrasp::io tablegrasp::pipeline tablegrasp::tracking tablegrasp::grasping
  PRIVATE tablegrasp_warnings tablegrasp_msgs ${ROSBAG_STORAGE_LIBRARY} roslz4 console_bridge class_loader
          ament_index_cpp rcutils)

# ---- the node -----------------------------------------------------------------------------------
add_executable(tablegrasp_node src/node_main.cpp src/node.cpp src/node_params.cpp)
set_target_properties(tablegrasp_node PROPERTIES CXX_STANDARD 17 CXX_STANDARD_REQUIRED ON CXX_EXTENSIONS OFF)
target_link_libraries(tablegrasp_node PRIVATE tablegrasp_warnings tablegrasp_ros tablegrasp_msgs nlohmann_json::nlohmann_json)

# ---- the ROS packages tablegrasp and tablegrasp_msgs, laid out as catkin lays them out ------------
# (lib/<package>/ for the node, share/<package>/ for package.xml, launch, config, rviz and the
# messages, a .catkin marker), so rospack, roslaunch and rosmsg find them: in the build tree under
# build/ros/devel (source build/ros/devel/setup.bash), installed under the prefix
# (source PREFIX/share/tablegrasp/setup.bash).
set(devel ${CMAKE_CURRENT_BINARY_DIR}/devel)
file(MAKE_DIRECTORY ${devel}/lib/tablegrasp ${devel}/share/tablegrasp ${devel}/share/tablegrasp_msgs)
file(TOUCH ${devel}/.catkin)
file(CREATE_LINK ${CMAKE_CURRENT_SOURCE_DIR}/package.xml ${devel}/share/tablegrasp/package.xml SYMBOLIC)
foreach(dir launch config rviz)
  file(CREATE_LINK ${CMAKE_CURRENT_SOURCE_DIR}/${dir} ${devel}/share/tablegrasp/${dir} SYMBOLIC)
endforeach()
foreach(item package.xml msg srv)
  file(CREATE_LINK ${CMAKE_CURRENT_SOURCE_DIR}/tablegrasp_msgs/${item} ${devel}/share/tablegrasp_msgs/${item} SYMBOLIC)
endforeach()
file(CREATE_LINK ${CMAKE_CURRENT_SOURCE_DIR}/setup.bash ${devel}/setup.bash SYMBOLIC)
file(CREATE_LINK ${gen_python} ${devel}/python SYMBOLIC)
add_custom_command(TARGET tablegrasp_node POST_BUILD
  COMMAND ${CMAKE_COMMAND} -E create_symlink $<TARGET_FILE:tablegrasp_node> ${devel}/lib/tablegrasp/tablegrasp_node)

install(TARGETS tablegrasp_node RUNTIME DESTINATION lib/tablegrasp)
install(DIRECTORY ${gen_include}/tablegrasp_msgs DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
install(DIRECTORY ${gen_python}/tablegrasp_msgs DESTINATION share/tablegrasp/python)
install(DIRECTORY tablegrasp_msgs/msg tablegrasp_msgs/srv DESTINATION share/tablegrasp_msgs)
install(FILES tablegrasp_msgs/package.xml DESTINATION share/tablegrasp_msgs)
install(FILES package.xml setup.bash DESTINATION share/tablegrasp)
install(DIRECTORY launch config rviz DESTINATION share/tablegrasp)
install(FILES ${devel}/.catkin DESTINATION .)

if(TABLEGRASP_BUILD_TESTS)
  add_subdirectory(tests)
endif()
if(TABLEGRASP_BUILD_BENCH)
  add_executable(tablegrasp_ros_bench bench/bench_node.cpp src/node.cpp)
  set_target_properties(tablegrasp_ros_bench PROPERTIES CXX_STANDARD 17 CXX_STANDARD_REQUIRED ON CXX_EXTENSIONS OFF)
  target_include_directories(tablegrasp_ros_bench PRIVATE src)
  target_link_libraries(tablegrasp_ros_bench PRIVATE tablegrasp_warnings tablegrasp_ros tablegrasp_msgs tablegrasp::sim
                                                     benchmark::benchmark)
endif()
