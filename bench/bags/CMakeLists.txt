# bench_bag_replay: a recorded drive read back, against the I/O floor (docs/benchmarks.md).
if(NOT TARGET roadwork_rosbag2)
  return()
endif()
add_executable(bench_bag_replay bag_replay_bench.cpp)
target_link_libraries(bench_bag_replay PRIVATE roadwork_rosbag2 roadwork_testing)
target_compile_definitions(bench_bag_replay PRIVATE ROADWORK_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
set_target_properties(bench_bag_replay PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/bin)
