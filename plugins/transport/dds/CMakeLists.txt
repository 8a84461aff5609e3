# Fast DDS transport: ROS 2 wire-compatible topics without ROS (docs/ros2.md).
#
# The IDL files under idl/ are the source of truth; fastddsgen (Debian package fastddsgen)
# compiles them at build time into roadwork_ros2_msgs, a library of its own because generated
# code compiles slowly. Nothing generated is committed.
find_package(fastcdr QUIET)
find_package(fastrtps QUIET)
find_program(FASTDDSGEN fastddsgen)
if(NOT fastrtps_FOUND OR NOT fastcdr_FOUND OR NOT FASTDDSGEN)
  message(STATUS "roadwork: Fast DDS (libfastrtps-dev, libfastcdr-dev, fastddsgen) not found: no DDS transport")
  return()
endif()

set(_idl_root ${CMAKE_CURRENT_SOURCE_DIR}/idl)
set(_gen_root ${CMAKE_CURRENT_BINARY_DIR}/generated)
file(GLOB_RECURSE _idls RELATIVE ${_idl_root} ${_idl_root}/*.idl)
list(SORT _idls)
set(_gen_sources)
foreach(_idl ${_idls})
  get_filename_component(_dir ${_idl} DIRECTORY)
  get_filename_component(_name ${_idl} NAME_WE)
  set(_out ${_gen_root}/${_dir})
  set(_files ${_out}/${_name}.cxx ${_out}/${_name}PubSubTypes.cxx)
  # fastddsgen also writes copies of the included types next to each output; only the file's
  # own pair is compiled, the included types come from their own folders.
  add_custom_command(
    OUTPUT ${_files} ${_out}/${_name}.h ${_out}/${_name}PubSubTypes.h
    COMMAND ${CMAKE_COMMAND} -E make_directory ${_out}
    COMMAND ${FASTDDSGEN} -replace -I ${_idl_root} -d ${_out} ${_idl_root}/${_idl}
    DEPENDS ${_idl_root}/${_idl}
    COMMENT "fastddsgen ${_idl}"
    VERBATIM)
  list(APPEND _gen_sources ${_files})
endforeach()

add_library(roadwork_ros2_msgs STATIC ${_gen_sources})
target_include_directories(roadwork_ros2_msgs PUBLIC ${_gen_root})
target_link_libraries(roadwork_ros2_msgs PUBLIC fastrtps fastcdr)
set_target_properties(roadwork_ros2_msgs PROPERTIES POSITION_INDEPENDENT_CODE ON)
target_compile_options(roadwork_ros2_msgs PRIVATE -w)  # generated code, not ours to warn about

# The library that knows the wire (participants, ROS 2 conversions) and nothing of nodes.
add_library(roadwork_dds STATIC participant.cpp ros2_convert.cpp)
target_include_directories(roadwork_dds PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(roadwork_dds PUBLIC roadwork_ros2_msgs RoadworkSDK::sdk)
set_target_properties(roadwork_dds PROPERTIES POSITION_INDEPENDENT_CODE ON)

roadwork_add_plugin(roadwork_transport_dds SOURCES dds_nodes.cpp LIBRARIES roadwork_dds)
