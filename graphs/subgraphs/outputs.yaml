description: The paper's three outputs - finished roadworks as GeoJSON, the textual summary, the annotated video
parameters:
  video: annotated.avi   # "" = no video
  video_scale: 0.5
  png_dir: ""            # "" = no PNG frames
inputs:
  ACTIVE: roadworks/active
  FINISHED: roadworks/finished
  DETECTIONS: detections
  CONTOURS: contours
  IMAGE: camera/image
  INFO: camera/info
  ODOM: odom
nodes:
  - name: geojson
    type: output.geojson
    inputs: {FINISHED: roadworks/finished}
  - name: summary
    type: output.summary
    inputs: {ACTIVE: roadworks/active, FINISHED: roadworks/finished}
  - name: video
    type: output.annotated_video
    options: {file: $(video), scale: $(video_scale), png_dir: $(png_dir)}
    inputs: {ACTIVE: roadworks/active, DETECTIONS: detections, CONTOURS: contours, IMAGE: camera/image,
             INFO: camera/info, ODOM: odom}
