# Point-cloud LiDAR tests (label lidar): the simulated spinning LiDAR, the PCL segmentation,
# outlines and ids, and both vehicles (LUX ECU and point cloud) through the same drives.
if(NOT TARGET roadwork_pointcloud_objects)
  return()
endif()
roadwork_add_test(lidar_spinning_test LABEL lidar
  SOURCES spinning_lidar_test.cpp
  LIBRARIES roadwork_simcore)
target_include_directories(lidar_spinning_test PRIVATE ${PROJECT_SOURCE_DIR}/tests/sim)

roadwork_add_test(lidar_pointcloud_objects_test LABEL lidar
  SOURCES pointcloud_objects_test.cpp
  LIBRARIES roadwork_pointcloud_objects roadwork_simcore)
target_include_directories(lidar_pointcloud_objects_test PRIVATE ${PROJECT_SOURCE_DIR}/tests/sim)

roadwork_add_test(lidar_graph_test LABEL lidar TIMEOUT 600
  SOURCES lidar_graph_test.cpp
  LIBRARIES nlohmann_json::nlohmann_json roadwork_eval)
add_dependencies(lidar_graph_test roadwork_sim roadwork_pointcloud)
