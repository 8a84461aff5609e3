# roadwork-eval (`roadwork eval`): localization accuracy of detected roadworks against the truth.
add_library(roadwork_eval STATIC eval_input.cpp eval_match.cpp eval_outline.cpp eval_report.cpp eval_map.cpp)
target_include_directories(roadwork_eval PUBLIC ${CMAKE_CURRENT_SOURCE_DIR} ${OpenCV_INCLUDE_DIRS})
target_link_libraries(roadwork_eval
  PUBLIC roadwork_sdk roadwork_sdk_geo nlohmann_json::nlohmann_json opencv_core opencv_imgproc opencv_imgcodecs)

add_executable(roadwork-eval main.cpp)
target_link_libraries(roadwork-eval PRIVATE roadwork_eval)
install(TARGETS roadwork-eval RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
