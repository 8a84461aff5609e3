# Command-line tools beside the runtime: tools/<name>/CMakeLists.txt builds `roadwork-<name>`
# into the bin folder, which `roadwork <name>` dispatches to.
file(GLOB _tool_lists RELATIVE ${CMAKE_CURRENT_SOURCE_DIR} ${CMAKE_CURRENT_SOURCE_DIR}/*/CMakeLists.txt)
list(SORT _tool_lists)
foreach(_list ${_tool_lists})
  get_filename_component(_dir ${_list} DIRECTORY)
  add_subdirectory(${_dir})
endforeach()
