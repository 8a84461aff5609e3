# bench_fusion: per-frame cost of projection, matching, tracking and aggregation (no CNN).
roadwork_add_benchmark(fusion SOURCES fusion_bench.cpp
  LIBRARIES roadwork_projection_core roadwork_matching_core roadwork_tracking_core roadwork_aggregation_core)

# bench_fusion_replay: tracker + aggregator per frame on the recorded frames of the suite drives.
add_executable(bench_fusion_replay fusion_replay.cpp)
target_link_libraries(bench_fusion_replay PRIVATE roadwork_testing roadwork_tracking_core roadwork_aggregation_core)
target_compile_definitions(bench_fusion_replay PRIVATE ROADWORK_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
add_dependencies(bench_fusion_replay roadwork_sim roadwork_projectors roadwork_matchers roadwork_trackers
  roadwork_aggregator_paper roadwork_detector_oracle roadwork_output_geojson roadwork_output_summary
  roadwork_output_annotated_video)
