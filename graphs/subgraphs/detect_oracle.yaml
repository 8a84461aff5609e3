description: The oracle detector (ground truth + noise) behind the same ports as subgraphs/detect_model.yaml
parameters:
  seed: 0
  model: ""   # unused: the oracle needs no network (kept so both detector subgraphs take the same options)
inputs:
  IMAGE: camera/image   # unused by the oracle
  TRUTH: camera/truth
  TRIGGER: lidar/objects
outputs:
  DETECTIONS: detections
nodes:
  - name: oracle
    type: detector.oracle
    options: {seed: $(seed)}
    inputs: {TRUTH: camera/truth, TRIGGER: lidar/objects}
    outputs: {DETECTIONS: detections}
