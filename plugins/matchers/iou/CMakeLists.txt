# IoU matchers: the algorithms as a static library (tests, benchmarks) and the plugin with
# matcher.paper and matcher.hungarian.
add_library(roadwork_matching_core STATIC box_matching.cpp hungarian.cpp)
target_include_directories(roadwork_matching_core PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(roadwork_matching_core PUBLIC RoadworkSDK::sdk)
set_target_properties(roadwork_matching_core PROPERTIES CXX_VISIBILITY_PRESET hidden VISIBILITY_INLINES_HIDDEN ON)

roadwork_add_plugin(roadwork_matchers SOURCES matcher_nodes.cpp LIBRARIES roadwork_matching_core)
