# output.summary: the paper's textual output, one line per frame and a final block.
add_library(roadwork_summary_text STATIC summary_text.cpp)
target_include_directories(roadwork_summary_text PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(roadwork_summary_text PUBLIC roadwork_sdk)

roadwork_add_plugin(roadwork_output_summary SOURCES summary_node.cpp
  LIBRARIES roadwork_summary_text)
