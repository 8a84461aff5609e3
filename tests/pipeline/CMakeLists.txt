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
roadwork_add_test(pipeline_object_points_test LABEL pipeline
  SOURCES object_points_test.cpp
  LIBRARIES roadwork_aggregation_core)
roadwork_add_test(pipeline_driven_path_test LABEL pipeline
  SOURCES driven_path_test.cpp
  LIBRARIES roadwork_aggregation_core)

# The nodes as the runtime loads them, through the harness.
roadwork_add_test(pipeline_nodes_test LABEL pipeline SOURCES fusion_nodes_test.cpp)
add_dependencies(pipeline_nodes_test roadwork_projectors roadwork_matchers roadwork_trackers
  roadwork_aggregator_paper roadwork_aggregator_curve_aware)

# The fusion graphs on the simulator's scenario suite (oracle detector, rendering off).
roadwork_add_test(pipeline_graph_test LABEL pipeline SOURCES graph_test.cpp
  LIBRARIES nlohmann_json::nlohmann_json RoadworkSDK::geo roadwork_eval TIMEOUT 600)
add_dependencies(pipeline_graph_test roadwork_projectors roadwork_matchers roadwork_trackers
  roadwork_aggregator_paper roadwork_aggregator_curve_aware roadwork_sim roadwork_detector_oracle
  roadwork_output_geojson roadwork_output_summary roadwork_output_annotated_video)
