description: replay detections from a CSV file, keep the confident ones, write them out
nodes:
  - name: replay
    type: acme.detection_csv
    options: {file: detections.csv}
    outputs: {DETECTIONS: detections/raw}
  - name: filter
    type: acme.score_filter
    inputs: {IN: detections/raw}
    outputs: {OUT: detections/confident}
  - name: writer
    type: acme.detection_csv_writer
    inputs: {IN: detections/confident}
