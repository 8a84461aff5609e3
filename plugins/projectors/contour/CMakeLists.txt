# Contour projection: the algorithm as a static library (tests, benchmarks) and the plugin.
add_library(roadwork_projection_core STATIC pose_history.cpp contour_projection.cpp)
target_include_directories(roadwork_projection_core PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(roadwork_projection_core PUBLIC RoadworkSDK::sdk)
set_target_properties(roadwork_projection_core PROPERTIES CXX_VISIBILITY_PRESET hidden VISIBILITY_INLINES_HIDDEN ON)

roadwork_add_plugin(roadwork_projectors SOURCES contour_node.cpp LIBRARIES roadwork_projection_core)
