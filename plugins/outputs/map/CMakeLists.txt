# output.map: finished roadworks of one vehicle straight into the fleet map (GeoPackage or PostGIS).
add_library(roadwork_map_reports STATIC map_reports.cpp)
target_include_directories(roadwork_map_reports PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(roadwork_map_reports PUBLIC roadwork_map roadwork_geojson_writer)

roadwork_add_plugin(roadwork_output_map SOURCES map_node.cpp LIBRARIES roadwork_map_reports)
