# An out-of-tree roadwork plugin, built against the installed SDK:
#   cmake -S . -B build -DCMAKE_PREFIX_PATH=<roadwork install prefix> [-DCMAKE_INSTALL_PREFIX=<yours>]
#   cmake --build build && cmake --install build     # -> <yours>/lib/roadwork/plugins
#   ROADWORK_PLUGIN_PATH=build roadwork plugins acme.match_recorder
cmake_minimum_required(VERSION 3.22)
project(acme_roadwork_plugins CXX)
set(CMAKE_CXX_STANDARD 17)

# Only the components the plugin uses: the node API (always), JSON for the recorder, and the
# test harness for the unit tests. No OpenCV, no GeographicLib.
find_package(RoadworkSDK 0.1 REQUIRED COMPONENTS json testing)

set(CMAKE_POSITION_INDEPENDENT_CODE ON)

# The nodes, compiled once for the plugin and for the unit tests.
add_library(acme_nodes OBJECT acme_detections.cpp match_recorder.cpp)
target_link_libraries(acme_nodes PUBLIC RoadworkSDK::sdk RoadworkSDK::json)

roadwork_add_plugin(acme_detections SOURCES plugin_entry.cpp $<TARGET_OBJECTS:acme_nodes> LIBRARIES RoadworkSDK::json)

# Unit tests with the SDK's harness (NodeRunner runs one node in process).
enable_testing()
find_package(GTest REQUIRED)
add_executable(acme_tests acme_detections_test.cpp match_recorder_test.cpp)
target_link_libraries(acme_tests PRIVATE acme_nodes RoadworkSDK::testing GTest::gtest GTest::gtest_main)
add_test(NAME acme_tests COMMAND acme_tests)
