# The roadwork map service: fleet merge, GeoPackage and PostGIS stores, WZDx feed, diff against
# official data, web map. Library `roadwork_map` (also linked by the output.map node) and the
# command `roadwork-map` (`roadwork map ...`).
find_package(GDAL CONFIG REQUIRED)
find_package(PkgConfig REQUIRED)
pkg_check_modules(LIBPQ REQUIRED IMPORTED_TARGET libpq)
pkg_check_modules(HTTPLIB REQUIRED IMPORTED_TARGET GLOBAL cpp-httplib)  # the server test links it too

add_library(roadwork_map STATIC
  src/model.cpp
  src/geometry.cpp
  src/merge.cpp
  src/drive_files.cpp
  src/store.cpp
  src/gpkg_store.cpp
  src/postgis_store.cpp
  src/site_json.cpp
  src/wzdx.cpp
  src/diff.cpp)
target_include_directories(roadwork_map PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/src)
target_link_libraries(roadwork_map
  PUBLIC roadwork_sdk roadwork_sdk_geo nlohmann_json::nlohmann_json
  PRIVATE GDAL::GDAL PkgConfig::LIBPQ opencv_core opencv_imgproc opencv_imgcodecs Threads::Threads)
target_include_directories(roadwork_map PRIVATE ${OpenCV_INCLUDE_DIRS})

# The web page, compiled into the server so that an installed binary needs no share folder.
set(ROADWORK_MAP_WEB_CPP ${CMAKE_CURRENT_BINARY_DIR}/web_assets.cpp)
add_custom_command(OUTPUT ${ROADWORK_MAP_WEB_CPP}
  COMMAND ${CMAKE_COMMAND} -DOUT=${ROADWORK_MAP_WEB_CPP} -DWEB_DIR=${CMAKE_CURRENT_SOURCE_DIR}/web
          -P ${CMAKE_CURRENT_SOURCE_DIR}/web/embed_assets.cmake
  DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/web/index.html ${CMAKE_CURRENT_SOURCE_DIR}/web/map.js
          ${CMAKE_CURRENT_SOURCE_DIR}/web/embed_assets.cmake
  COMMENT "Embedding the web map page")

add_executable(roadwork-map
  cli/main.cpp
  cli/cmd_ingest.cpp
  cli/cmd_sites.cpp
  cli/cmd_wzdx.cpp
  cli/cmd_diff.cpp
  cli/cmd_serve.cpp
  cli/cmd_bench.cpp
  ${ROADWORK_MAP_WEB_CPP})
target_include_directories(roadwork-map PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/cli)
target_link_libraries(roadwork-map PRIVATE roadwork_map GDAL::GDAL PkgConfig::HTTPLIB Threads::Threads)
install(TARGETS roadwork-map RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
