# The aggregation engine shared by aggregator.paper and aggregator.curve_aware (and used directly
# by the tests and benchmarks): a static library, no plugin of its own.
add_library(roadwork_aggregation_core STATIC
  object_points.cpp
  coverage.cpp
  driven_path.cpp
  grouping.cpp
  roadwork_aggregator.cpp
  aggregator_node.cpp)
target_include_directories(roadwork_aggregation_core PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(roadwork_aggregation_core PUBLIC RoadworkSDK::sdk)
set_target_properties(roadwork_aggregation_core PROPERTIES CXX_VISIBILITY_PRESET hidden VISIBILITY_INLINES_HIDDEN ON)
