# The model, the fleet merge and the GeoPackage store; the three-vehicle fleet drives.
roadwork_add_test(map_merge_tests LABEL map SOURCES merge_test.cpp LIBRARIES roadwork_map)
roadwork_add_test(map_fleet_tests LABEL map SOURCES fleet_test.cpp LIBRARIES roadwork_map nlohmann_json::nlohmann_json)
add_dependencies(map_fleet_tests roadwork roadwork-map roadwork_output_geojson roadwork_output_track)
# The same three drives live over DDS (loopback, a domain of the test's own): three processes.
if(TARGET roadwork_transport_dds)
  roadwork_add_test(map_fleet_dds_tests LABEL map TIMEOUT 400 SOURCES fleet_dds_test.cpp LIBRARIES roadwork_map)
  add_dependencies(map_fleet_dds_tests roadwork roadwork_output_map roadwork_output_geojson roadwork_output_track
    roadwork_transport_dds)
endif()
