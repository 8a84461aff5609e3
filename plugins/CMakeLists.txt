# One folder per plugin library, grouped by kind: plugins/<kind>/<plugin>/CMakeLists.txt.
# Every such folder is picked up; a plugin that needs an optional dependency checks for it itself.
file(GLOB _plugin_lists RELATIVE ${CMAKE_CURRENT_SOURCE_DIR} ${CMAKE_CURRENT_SOURCE_DIR}/*/*/CMakeLists.txt)
list(SORT _plugin_lists)
# The transport first: other plugins (the rosbag2 nodes) build on its message library.
list(FILTER _plugin_lists EXCLUDE REGEX "^transport/")
file(GLOB _transport_lists RELATIVE ${CMAKE_CURRENT_SOURCE_DIR} ${CMAKE_CURRENT_SOURCE_DIR}/transport/*/CMakeLists.txt)
list(SORT _transport_lists)
list(PREPEND _plugin_lists ${_transport_lists})
foreach(_list ${_plugin_lists})
  get_filename_component(_dir ${_list} DIRECTORY)
  add_subdirectory(${_dir})
endforeach()
