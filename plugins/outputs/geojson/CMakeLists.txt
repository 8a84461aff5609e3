# output.geojson: finished roadworks as RFC 7946 GeoJSON with UTM properties.
add_library(roadwork_geojson_writer STATIC roadwork_geojson.cpp finished_roadworks_file.cpp drive_clock.cpp)
target_include_directories(roadwork_geojson_writer PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(roadwork_geojson_writer
  PUBLIC roadwork_sdk roadwork_sdk_geo nlohmann_json::nlohmann_json)

roadwork_add_plugin(roadwork_output_geojson SOURCES geojson_node.cpp LIBRARIES roadwork_geojson_writer)
