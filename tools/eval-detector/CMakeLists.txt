# roadwork-eval-detector (`roadwork eval-detector`): detector metrics on held-out renders.
add_library(roadwork_eval_detector_metrics STATIC detector_metrics.cpp dataset_classes.cpp)
target_include_directories(roadwork_eval_detector_metrics PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(roadwork_eval_detector_metrics PUBLIC RoadworkSDK::sdk PRIVATE yaml-cpp)

add_executable(roadwork-eval-detector main.cpp)
target_link_libraries(roadwork-eval-detector PRIVATE roadwork_eval_detector_metrics roadwork_testing RoadworkSDK::opencv
  nlohmann_json::nlohmann_json opencv_core opencv_imgproc opencv_imgcodecs)
install(TARGETS roadwork-eval-detector RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
