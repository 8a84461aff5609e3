# Helpers shared by the output plugins (linked statically into each of them).
add_library(roadwork_output_common STATIC atomic_file.cpp)
target_include_directories(roadwork_output_common PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(roadwork_output_common PUBLIC roadwork_sdk)
