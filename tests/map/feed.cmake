# The WZDx feed, the site JSON, `roadwork map wzdx` and `roadwork map serve` with its web page.
#
# map_feed_test and map_serve_test write every feed they make into <build>/tests/map_feeds/;
# map_wzdx_schema then validates all of them against the official WZDx 4.2 schemas in
# ../shared/wzdx/ (the folder beside the repository, in the dev tree and in CI). The two test
# programs are the fixture's setup, so `ctest -R map_wzdx_schema` runs them first.
set(ROADWORK_MAP_FEED_DIR ${PROJECT_BINARY_DIR}/tests/map_feeds)

# roadwork_add_test, with every test of the program also a setup of the feed files' fixture.
function(map_feed_writer_test name)
  cmake_parse_arguments(ARG "" "TIMEOUT" "SOURCES;LIBRARIES" ${ARGN})
  add_executable(${name} ${ARG_SOURCES})
  target_link_libraries(${name} PRIVATE GTest::gtest GTest::gtest_main roadwork_testing ${ARG_LIBRARIES})
  target_include_directories(${name} PRIVATE ${PROJECT_SOURCE_DIR}/tests/support)
  set_target_properties(${name} PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/tests)
  target_compile_definitions(${name} PRIVATE
    ROADWORK_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
    ROADWORK_BINARY_DIR="${PROJECT_BINARY_DIR}")
  add_dependencies(${name} roadwork-map)  # the tests run the command
  gtest_discover_tests(${name}
    WORKING_DIRECTORY ${PROJECT_SOURCE_DIR}
    PROPERTIES LABELS map TIMEOUT ${ARG_TIMEOUT} FIXTURES_SETUP map_wzdx_feeds
    DISCOVERY_TIMEOUT 60)
endfunction()

map_feed_writer_test(map_feed_test TIMEOUT 120
  SOURCES feed_test.cpp
  LIBRARIES roadwork_map)

# Starts the server, reads it over loopback and drives the page in headless Chromium.
map_feed_writer_test(map_serve_test TIMEOUT 180
  SOURCES serve_test.cpp
  LIBRARIES roadwork_map PkgConfig::HTTPLIB opencv_core opencv_imgcodecs)
target_include_directories(map_serve_test PRIVATE ${OpenCV_INCLUDE_DIRS})

# Debian's python3-jsonschema (4.10); the examples beside the schemas and a broken feed are its
# controls. Every feed the two programs above write must be there.
add_test(NAME map_wzdx_schema
  COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/validate_wzdx.py
          --shared ${PROJECT_SOURCE_DIR}/../shared --with-controls ${ROADWORK_MAP_FEED_DIR}
          --expect one_site.geojson states.geojson degenerate.geojson empty.geojson stale.geojson
                   bad_utf8.geojson cli.geojson serve.geojson)
set_tests_properties(map_wzdx_schema PROPERTIES LABELS map TIMEOUT 120 FIXTURES_REQUIRED map_wzdx_feeds)
