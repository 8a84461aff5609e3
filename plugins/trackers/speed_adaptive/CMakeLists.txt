# Speed-adaptive tracker: the algorithm as a static library (tests, benchmarks) and the plugin.
add_library(roadwork_tracking_core STATIC object_tracker.cpp)
target_include_directories(roadwork_tracking_core PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(roadwork_tracking_core PUBLIC RoadworkSDK::sdk)
set_target_properties(roadwork_tracking_core PROPERTIES CXX_VISIBILITY_PRESET hidden VISIBILITY_INLINES_HIDDEN ON)

roadwork_add_plugin(roadwork_trackers SOURCES tracker_node.cpp LIBRARIES roadwork_tracking_core)
