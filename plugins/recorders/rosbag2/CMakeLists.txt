# rosbag2 bags (sqlite3 and MCAP) and the player and recorder nodes over them (docs/bags.md).
# The storage library needs libsqlite3, libzstd, liblz4 and zlib; the nodes also the DDS
# transport's generated types (CDR).
find_package(PkgConfig QUIET)
if(PkgConfig_FOUND)
  pkg_check_modules(ROSBAG_DEPS QUIET IMPORTED_TARGET sqlite3 libzstd liblz4 zlib)
endif()
if(NOT ROSBAG_DEPS_FOUND)
  message(STATUS "roadwork: sqlite3/zstd/lz4/zlib development files not found: no rosbag2 support")
  return()
endif()

add_library(roadwork_rosbag2 STATIC bag.cpp sqlite3_storage.cpp mcap_storage.cpp metadata.cpp)
target_include_directories(roadwork_rosbag2 PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(roadwork_rosbag2 PUBLIC RoadworkSDK::sdk PRIVATE PkgConfig::ROSBAG_DEPS yaml-cpp)
set_target_properties(roadwork_rosbag2 PROPERTIES POSITION_INDEPENDENT_CODE ON)

if(TARGET roadwork_dds)
  roadwork_add_plugin(roadwork_bag_nodes SOURCES bag_nodes.cpp LIBRARIES roadwork_rosbag2 roadwork_dds)
endif()
