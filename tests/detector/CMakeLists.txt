# Detector tests (label `detector`): the shared YOLO code and both backends, the oracle, the
# Python tools (export consistency, Ultralytics conversion, a training smoke run).
roadwork_add_test(detector_yolo_opencv_test LABEL detector
  SOURCES yolo_opencv_test.cpp
  LIBRARIES roadwork_yolo_common opencv_imgcodecs)
add_dependencies(detector_yolo_opencv_test roadwork_detector_yolo_opencv)
file(MAKE_DIRECTORY ${PROJECT_BINARY_DIR}/tests/detector)


if(TARGET roadwork_yolo_torch_backend)
  roadwork_add_test(detector_yolo_torch_test LABEL detector
    SOURCES yolo_torch_test.cpp
    LIBRARIES roadwork_yolo_torch_backend opencv_imgcodecs)
  add_dependencies(detector_yolo_torch_test roadwork_detector_yolo_torch)
endif()

roadwork_add_test(detector_oracle_test LABEL detector
  SOURCES oracle_test.cpp
  LIBRARIES roadwork_oracle_model)
add_dependencies(detector_oracle_test roadwork_detector_oracle)

roadwork_add_test(detector_eval_metrics_test LABEL detector
  SOURCES eval_metrics_test.cpp
  LIBRARIES roadwork_eval_detector_metrics)

# `roadwork eval-detector` as users run it: renders two small sets with roadwork-sim first.
roadwork_add_test(detector_eval_cli_test LABEL detector TIMEOUT 300
  SOURCES eval_detector_cli_test.cpp
  LIBRARIES nlohmann_json::nlohmann_json)
add_dependencies(detector_eval_cli_test roadwork roadwork-eval-detector roadwork-sim roadwork_detector_yolo_opencv)

# The real model in a whole graph (simulator + fusion + outputs): needs the plugins built.
roadwork_add_test(detector_graph_test LABEL detector TIMEOUT 600
  SOURCES graph_real_model_test.cpp
  LIBRARIES roadwork_eval)
add_dependencies(detector_graph_test roadwork_detector_yolo_opencv roadwork_sim roadwork_projectors roadwork_matchers
  roadwork_trackers roadwork_aggregator_paper roadwork_output_geojson roadwork_output_summary roadwork_output_annotated_video)

# The Python tools (training, export, conversion) with Debian's python3-torch/onnx/opencv.
if(EXISTS /usr/bin/python3)
  add_test(NAME detector_python_tools
    COMMAND /usr/bin/python3 -m unittest -v ${CMAKE_CURRENT_SOURCE_DIR}/python/test_detector_tools.py)
  set_tests_properties(detector_python_tools PROPERTIES LABELS detector TIMEOUT 300
    WORKING_DIRECTORY ${PROJECT_SOURCE_DIR})
  # The real-photograph mix of the training: class names, evaluation splits refused, composites.
  add_test(NAME detector_photo_mix
    COMMAND /usr/bin/python3 -m unittest -v ${CMAKE_CURRENT_SOURCE_DIR}/python/test_photo_mix.py)
  set_tests_properties(detector_photo_mix PROPERTIES LABELS detector TIMEOUT 120
    WORKING_DIRECTORY ${PROJECT_SOURCE_DIR})
  # Bring your own YOLO: YOLOv8/YOLO11 exports converted and checked against torch (YOLO11m included).
  add_test(NAME detector_byo_yolo
    COMMAND /usr/bin/python3 -m unittest -v ${CMAKE_CURRENT_SOURCE_DIR}/python/test_byo_yolo.py)
  set_tests_properties(detector_byo_yolo PROPERTIES LABELS detector TIMEOUT 600
    WORKING_DIRECTORY ${PROJECT_SOURCE_DIR})
endif()
