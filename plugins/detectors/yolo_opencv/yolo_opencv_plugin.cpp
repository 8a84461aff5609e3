// detector.yolo_opencv: YOLOv8/YOLO11-style ONNX models through OpenCV DNN.
#include <roadwork/plugin.h>

#include "roadwork_yolo/detector.h"
#include "roadwork_yolo/opencv_backend.h"

ROADWORK_PLUGIN("roadwork_detector_yolo_opencv", "1.0.0",
                roadwork::node_type<roadwork::yolo::YoloNode<roadwork::yolo::OpenCvBackend>>(
                    "detector.yolo_opencv", roadwork::kind::kDetector,
                    "YOLO roadwork detector on OpenCV DNN (ONNX, decoded or raw three-map head)"))
