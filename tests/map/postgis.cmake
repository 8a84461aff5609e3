# The stores' tests (label map): one contract suite run against both stores, and four writer
# processes at once. The PostGIS half runs against a throwaway cluster that the CTest fixture
# `postgis` starts before the first test needing it and stops after the last
# (tests/map/pg_cluster.sh). Without the PostgreSQL server the fixture fails and says what to
# install: these tests are not skipped.
find_package(PkgConfig REQUIRED)
pkg_check_modules(ROADWORK_TEST_LIBPQ REQUIRED IMPORTED_TARGET libpq)

# The cluster lives in the build tree; its unix socket path must fit 108 bytes, so a deep build
# tree gets a fixed folder in /tmp named after it instead.
set(ROADWORK_TEST_PG_DIR ${PROJECT_BINARY_DIR}/tests/map/pg)
string(LENGTH "${ROADWORK_TEST_PG_DIR}" _pg_dir_length)
if(_pg_dir_length GREATER 90 OR ROADWORK_TEST_PG_DIR MATCHES "[ '\"\\\\]")
  string(MD5 _build_hash "${PROJECT_BINARY_DIR}")
  string(SUBSTRING "${_build_hash}" 0 12 _build_hash)
  set(ROADWORK_TEST_PG_DIR /tmp/roadwork-pg-${_build_hash})
endif()
set(ROADWORK_TEST_PG "host=${ROADWORK_TEST_PG_DIR} port=5432 dbname=roadwork_test user=postgres")

add_test(NAME map_postgis_start COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/pg_cluster.sh start ${ROADWORK_TEST_PG_DIR})
set_tests_properties(map_postgis_start PROPERTIES FIXTURES_SETUP postgis LABELS map TIMEOUT 120)
add_test(NAME map_postgis_stop COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/pg_cluster.sh stop ${ROADWORK_TEST_PG_DIR})
set_tests_properties(map_postgis_stop PROPERTIES FIXTURES_CLEANUP postgis LABELS map TIMEOUT 120)

# Every test of these two gets the fixture and the conninfo.
set(_postgis_test_properties FIXTURES_REQUIRED postgis ENVIRONMENT "ROADWORK_TEST_PG=${ROADWORK_TEST_PG}")
roadwork_add_test(map_store_contract_test LABEL map
  SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/store_contract_test.cpp
  LIBRARIES roadwork_map PkgConfig::ROADWORK_TEST_LIBPQ
  PROPERTIES ${_postgis_test_properties})
roadwork_add_test(map_concurrent_writers_test LABEL map
  SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/concurrent_writers_test.cpp
  LIBRARIES roadwork_map PkgConfig::ROADWORK_TEST_LIBPQ
  PROPERTIES ${_postgis_test_properties})
