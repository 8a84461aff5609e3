// detector.yolo_torch: the same detector node on LibTorch (TorchScript export of the network).
#include <roadwork/plugin.h>

#include "roadwork_yolo/detector.h"
#include "torch_backend.h"

ROADWORK_PLUGIN("roadwork_detector_yolo_torch", "1.0.0",
                roadwork::node_type<roadwork::yolo::YoloNode<roadwork::yolo::TorchBackend>>(
                    "detector.yolo_torch", roadwork::kind::kDetector,
                    "YOLO roadwork detector on LibTorch (TorchScript, same options and ports as detector.yolo_opencv)"))
