# output.track: the vehicle's path as GeoJSON with UTC times, for the map service.
add_library(roadwork_track_writer STATIC track_file.cpp)
target_include_directories(roadwork_track_writer PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(roadwork_track_writer PUBLIC roadwork_geojson_writer)

roadwork_add_plugin(roadwork_output_track SOURCES track_node.cpp LIBRARIES roadwork_track_writer)
