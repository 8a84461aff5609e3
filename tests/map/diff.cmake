# roadwork map diff (label map): the official data in GeoJSON, GeoPackage, Shapefile and WZDx
# against a GeoPackage map, the classification rules, bad official files, and the command's
# exit codes, JSON and PNG. The tests write their official files with GDAL themselves.
find_package(GDAL CONFIG REQUIRED)
roadwork_add_test(map_diff_tests LABEL map SOURCES diff_test.cpp
  LIBRARIES roadwork_map GDAL::GDAL nlohmann_json::nlohmann_json opencv_core opencv_imgcodecs)
target_include_directories(map_diff_tests PRIVATE ${OpenCV_INCLUDE_DIRS})
add_dependencies(map_diff_tests roadwork-map)
