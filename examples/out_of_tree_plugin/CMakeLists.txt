# An out-of-tree roadwork plugin, built against the installed SDK:
#   cmake -S . -B build -DCMAKE_PREFIX_PATH=<roadwork install prefix>
#   cmake --build build
#   ROADWORK_PLUGIN_PATH=build roadwork plugins acme.score_filter
cmake_minimum_required(VERSION 3.22)
project(acme_roadwork_plugins CXX)
set(CMAKE_CXX_STANDARD 17)

find_package(RoadworkSDK 0.1 REQUIRED)

set(CMAKE_POSITION_INDEPENDENT_CODE ON)

# The nodes, compiled once for the plugin and for the unit test.
add_library(acme_detections_nodes OBJECT acme_detections.cpp)
target_link_libraries(acme_detections_nodes PUBLIC RoadworkSDK::sdk)

roadwork_add_plugin(acme_detections SOURCES plugin_entry.cpp $<TARGET_OBJECTS:acme_detections_nodes>)

# Unit test with the SDK's harness (NodeRunner runs one node in process).
enable_testing()
find_package(GTest REQUIRED)
add_executable(acme_detections_test acme_detections_test.cpp)
target_link_libraries(acme_detections_test PRIVATE acme_detections_nodes RoadworkSDK::testing GTest::gtest GTest::gtest_main)
add_test(NAME acme_detections_test COMMAND acme_detections_test)
