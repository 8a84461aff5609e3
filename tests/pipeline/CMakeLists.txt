# Fusion pipeline tests (label pipeline): unit tests of each stage's algorithm library, node
# tests through the harness, and graph-level tests on the simulator's scenario suite.
roadwork_add_test(pipeline_projection_test LABEL pipeline
  SOURCES projection_test.cpp
  LIBRARIES roadwork_projection_core)
roadwork_add_test(pipeline_matching_test LABEL pipeline
  SOURCES matching_test.cpp
  LIBRARIES roadwork_matching_core roadwork_projection_core)
roadwork_add_test(pipeline_tracker_test LABEL pipeline
  SOURCES tracker_test.cpp
  LIBRARIES roadwork_tracking_core)
roadwork_add_test(pipeline_aggregator_test LABEL pipeline
  SOURCES aggregator_test.cpp
  LIBRARIES roadwork_aggregation_core)
