description: The embedded YOLO model on OpenCV DNN behind the same ports as subgraphs/detect_oracle.yaml
parameters:
  seed: 0     # unused: the network is deterministic
  model: ../../models/roadwork_yolo_raw.onnx
inputs:
  IMAGE: camera/image
  TRUTH: camera/truth   # unused by the network
  TRIGGER: lidar/objects
outputs:
  DETECTIONS: detections
nodes:
  - name: yolo
    type: detector.yolo_opencv
    options: {model: $(model)}
    inputs: {IMAGE: camera/image, TRIGGER: lidar/objects}
    outputs: {DETECTIONS: detections}
