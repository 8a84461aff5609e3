# The Ibeo LUX / ECU protocol (docs/lidar.md, FORMAT.md): a library with no framework dependency
# (the fuzz target and the parse benchmark link it alone; ibeo_tcp.cpp is its POSIX socket client),
# the conversions to the SDK's messages, and the IDC reader, live TCP client and IDC writer nodes
# over them.
add_library(roadwork_ibeo_protocol STATIC
  ibeo_header.cpp ibeo_objects.cpp ibeo_scan.cpp ibeo_writer.cpp idc_file.cpp ibeo_tcp.cpp)
target_include_directories(roadwork_ibeo_protocol PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
set_target_properties(roadwork_ibeo_protocol PROPERTIES POSITION_INDEPENDENT_CODE ON
                      CXX_VISIBILITY_PRESET hidden VISIBILITY_INLINES_HIDDEN ON)

add_library(roadwork_ibeo_convert STATIC ibeo_convert.cpp)
target_include_directories(roadwork_ibeo_convert PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(roadwork_ibeo_convert PUBLIC roadwork_ibeo_protocol RoadworkSDK::sdk)
set_target_properties(roadwork_ibeo_convert PROPERTIES POSITION_INDEPENDENT_CODE ON
                      CXX_VISIBILITY_PRESET hidden VISIBILITY_INLINES_HIDDEN ON)

roadwork_add_plugin(roadwork_ibeo SOURCES ibeo_nodes.cpp LIBRARIES roadwork_ibeo_convert)
