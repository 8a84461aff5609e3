# bench_pointcloud_objects: point clouds -> LiDAR objects per scan on one core, 64 and 128 beams
# (docs/benchmarks.md). Prints median and p99 per scan and per stage.
if(NOT TARGET roadwork_pointcloud_objects)
  return()
endif()
add_executable(bench_pointcloud_objects pointcloud_objects_bench.cpp)
target_link_libraries(bench_pointcloud_objects PRIVATE roadwork_pointcloud_objects roadwork_simcore)
target_compile_definitions(bench_pointcloud_objects PRIVATE ROADWORK_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
set_target_properties(bench_pointcloud_objects PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/bin)
