# output.annotated_video: camera frames with CNN boxes, contour boxes and roadwork areas.
add_library(roadwork_annotate STATIC annotate.cpp ground_projection.cpp annotated_video_file.cpp)
target_include_directories(roadwork_annotate PUBLIC ${CMAKE_CURRENT_SOURCE_DIR} ${OpenCV_INCLUDE_DIRS})
target_link_libraries(roadwork_annotate
  PUBLIC roadwork_sdk roadwork_sdk_opencv opencv_core opencv_imgproc opencv_imgcodecs opencv_videoio)

roadwork_add_plugin(roadwork_output_annotated_video SOURCES annotated_video_node.cpp
  LIBRARIES roadwork_annotate)
