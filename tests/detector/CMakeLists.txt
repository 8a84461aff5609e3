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
