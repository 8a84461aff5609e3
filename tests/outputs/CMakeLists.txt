roadwork_add_test(outputs_tests LABEL pipeline
  SOURCES geojson_writer_test.cpp atomic_file_test.cpp summary_text_test.cpp annotated_video_test.cpp
  LIBRARIES roadwork_geojson_writer roadwork_summary_text roadwork_annotate)

# The nodes as the runtime loads them, through the harness.
roadwork_add_test(outputs_nodes_tests LABEL pipeline SOURCES output_nodes_test.cpp
  LIBRARIES nlohmann_json::nlohmann_json opencv_core opencv_imgproc opencv_imgcodecs opencv_videoio)
target_include_directories(outputs_nodes_tests PRIVATE ${OpenCV_INCLUDE_DIRS})
add_dependencies(outputs_nodes_tests roadwork_output_geojson roadwork_output_summary roadwork_output_annotated_video)
