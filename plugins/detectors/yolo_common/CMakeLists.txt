# Code shared by the YOLO detector backends, the evaluation tool and the tests: letterbox,
# layout detection and decode (decoded and raw three-map heads), per-class NMS, ONNX metadata,
# class names, the detector node, and the OpenCV DNN backend.
add_library(roadwork_yolo_common STATIC
  src/letterbox.cpp
  src/decode.cpp
  src/onnx_info.cpp
  src/class_names.cpp
  src/detector.cpp
  src/opencv_backend.cpp
  src/opencv46_checks.cpp)
target_include_directories(roadwork_yolo_common PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(roadwork_yolo_common PUBLIC RoadworkSDK::sdk RoadworkSDK::opencv opencv_core opencv_imgproc opencv_dnn)
set_target_properties(roadwork_yolo_common PROPERTIES POSITION_INDEPENDENT_CODE ON)
