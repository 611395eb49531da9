add_executable(tablegrasp_bench bench_segmentation.cpp bench_tracking.cpp bench_grasping.cpp bench_loop.cpp)
target_link_libraries(tablegrasp_bench PRIVATE tablegrasp_pipeline tablegrasp_grasping tablegrasp_tracking tablegrasp_sim tablegrasp_io
                                               benchmark::benchmark)
# PCL's mug cloud (a real frame) from the shared data, when it is there; TABLEGRASP_MUG_PCD overrides.
target_compile_definitions(tablegrasp_bench PRIVATE
                           TABLEGRASP_MUG_PCD="${PROJECT_SOURCE_DIR}/../shared/data/real/table_scene_mug_stereo_textured.pcd")
if(TABLEGRASP_WITH_PCL)
  # PCL's CMake config drags in VTK, whose Debian config fails without MPI; the stages compared
  # need none of it, so the PCL libraries are named directly.
  find_path(PCL_INCLUDE_DIR pcl/point_cloud.h PATH_SUFFIXES pcl-1.13 REQUIRED)
  set(pcl_libraries)
  foreach(component common features segmentation surface search kdtree filters sample_consensus octree)
    find_library(PCL_${component}_LIBRARY pcl_${component} REQUIRED)
    list(APPEND pcl_libraries ${PCL_${component}_LIBRARY})
  endforeach()
  find_package(Boost REQUIRED)
  target_compile_definitions(tablegrasp_bench PRIVATE TABLEGRASP_WITH_PCL)
  target_include_directories(tablegrasp_bench SYSTEM PRIVATE ${PCL_INCLUDE_DIR})
  target_link_libraries(tablegrasp_bench PRIVATE ${pcl_libraries} Boost::boost)
endif()
