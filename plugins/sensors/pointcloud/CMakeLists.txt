# Point clouds -> LiDAR objects on PCL (docs/lidar.md). PCL sits behind cloud_segmentation.cpp in
# a library of its own (it compiles slowly); contour, tracking and the node never include it.
# pkg-config rather than PCLConfig.cmake: the latter also looks for VTK (visualization), which a
# --no-install-recommends libpcl-dev lacks in part, and which these components never need.
find_package(PkgConfig QUIET)
if(PkgConfig_FOUND)
  pkg_check_modules(PCL QUIET IMPORTED_TARGET
                    pcl_common pcl_filters pcl_sample_consensus pcl_segmentation pcl_search pcl_kdtree pcl_geometry)
endif()
if(NOT PCL_FOUND)
  message(STATUS "roadwork: PCL (libpcl-dev) not found: no point-cloud LiDAR objects")
  return()
endif()

add_library(roadwork_pcl_segmentation STATIC cloud_segmentation.cpp)
target_include_directories(roadwork_pcl_segmentation PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(roadwork_pcl_segmentation PUBLIC RoadworkSDK::sdk PRIVATE PkgConfig::PCL)
set_target_properties(roadwork_pcl_segmentation PROPERTIES POSITION_INDEPENDENT_CODE ON
                      CXX_VISIBILITY_PRESET hidden VISIBILITY_INLINES_HIDDEN ON)

add_library(roadwork_pointcloud_objects STATIC footprint_contour.cpp cluster_tracker.cpp cloud_objects.cpp)
target_include_directories(roadwork_pointcloud_objects PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(roadwork_pointcloud_objects PUBLIC roadwork_pcl_segmentation RoadworkSDK::sdk)
set_target_properties(roadwork_pointcloud_objects PROPERTIES POSITION_INDEPENDENT_CODE ON
                      CXX_VISIBILITY_PRESET hidden VISIBILITY_INLINES_HIDDEN ON)

# The projector's odometry propagation carries a pose to the scan's time.
roadwork_add_plugin(roadwork_pointcloud SOURCES pointcloud_nodes.cpp
                    LIBRARIES roadwork_pointcloud_objects roadwork_projection_core)
