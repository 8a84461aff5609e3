# bench_fusion: per-frame cost of projection, matching, tracking and aggregation (no CNN).
roadwork_add_benchmark(fusion SOURCES fusion_bench.cpp
  LIBRARIES roadwork_projection_core roadwork_matching_core roadwork_tracking_core roadwork_aggregation_core)
