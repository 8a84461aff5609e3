# One folder per plugin library, grouped by kind: plugins/<kind>/<plugin>/CMakeLists.txt.
# Every such folder is picked up; a plugin that needs an optional dependency checks for it itself.
file(GLOB _plugin_lists RELATIVE ${CMAKE_CURRENT_SOURCE_DIR} ${CMAKE_CURRENT_SOURCE_DIR}/*/*/CMakeLists.txt)
list(SORT _plugin_lists)
foreach(_list ${_plugin_lists})
  get_filename_component(_dir ${_list} DIRECTORY)
  add_subdirectory(${_dir})
endforeach()
