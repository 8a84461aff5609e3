# roadwork_add_plugin(<name> SOURCES <src>... [LIBRARIES <lib>...])
#
# Builds a plugin library: a shared module exporting only `roadwork_plugin_entry`, linked
# against the SDK. In the roadwork tree it lands in the build's plugin folder; out of tree it
# lands in ${CMAKE_CURRENT_BINARY_DIR} (point ROADWORK_PLUGIN_PATH there), and `cmake --install`
# puts it in <CMAKE_INSTALL_PREFIX>/${ROADWORK_PLUGIN_INSTALL_DIR} under the plugin's own prefix
# (docs/plugin-guide.md: telling `roadwork` where that is).
function(roadwork_add_plugin name)
  cmake_parse_arguments(ARG "" "" "SOURCES;LIBRARIES" ${ARGN})
  add_library(${name} MODULE ${ARG_SOURCES})
  target_link_libraries(${name} PRIVATE RoadworkSDK::sdk ${ARG_LIBRARIES})
  set_target_properties(${name} PROPERTIES
    PREFIX "lib"
    CXX_VISIBILITY_PRESET hidden
    VISIBILITY_INLINES_HIDDEN ON)
  if(DEFINED ROADWORK_PLUGIN_OUTPUT_DIR)
    set_target_properties(${name} PROPERTIES LIBRARY_OUTPUT_DIRECTORY ${ROADWORK_PLUGIN_OUTPUT_DIR})
  endif()
  if(DEFINED ROADWORK_PLUGIN_INSTALL_DIR)
    # Relative: it follows the CMAKE_INSTALL_PREFIX of whoever builds the plugin.
    install(TARGETS ${name} LIBRARY DESTINATION ${ROADWORK_PLUGIN_INSTALL_DIR})
  endif()
endfunction()
