# The model as a static library (unit tests use it directly), the node as the plugin.
add_library(roadwork_oracle_model STATIC oracle.cpp)
target_include_directories(roadwork_oracle_model PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(roadwork_oracle_model PUBLIC RoadworkSDK::sdk)
set_target_properties(roadwork_oracle_model PROPERTIES POSITION_INDEPENDENT_CODE ON)
roadwork_add_plugin(roadwork_detector_oracle SOURCES oracle_plugin.cpp LIBRARIES roadwork_oracle_model)
