# bench_dds_images: camera frames between two processes over DDS (docs/benchmarks.md).
if(NOT TARGET roadwork_dds)
  return()
endif()
add_executable(bench_dds_images dds_images_bench.cpp)
target_link_libraries(bench_dds_images PRIVATE roadwork_dds)
set_target_properties(bench_dds_images PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/bin)
