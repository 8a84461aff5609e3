description: The paper's three outputs - finished roadworks as GeoJSON, the textual summary, the annotated video - and the track the map service dates them with
parameters:
  video: annotated.avi   # "" = no video
  video_scale: 0.5
  png_dir: ""            # "" = no PNG frames
  vehicle: ""            # vehicle name in roadworks.geojson and track.geojson; "" = this computer's host name
  drive_start_utc: ""    # UTC of sensor time 0; "" = sensor time if it counts from the epoch, else the run's start
inputs:
  ACTIVE: roadworks/active
  FINISHED: roadworks/finished
  DETECTIONS: detections
  CONTOURS: contours
  IMAGE: camera/image
  INFO: camera/info
  ODOM: odom
  ORIGIN: geo/origin
nodes:
  - name: geojson
    type: output.geojson
    options: {vehicle: $(vehicle), drive_start_utc: $(drive_start_utc)}
    inputs: {FINISHED: roadworks/finished}
  # Where and when the vehicle drove: `roadwork map ingest` needs it to tell that a site is gone.
  - name: track
    type: output.track
    options: {vehicle: $(vehicle), drive_start_utc: $(drive_start_utc)}
    inputs: {ODOM: odom, ORIGIN: geo/origin}
  - name: summary
    type: output.summary
    inputs: {ACTIVE: roadworks/active, FINISHED: roadworks/finished}
  - name: video
    type: output.annotated_video
    options: {file: $(video), scale: $(video_scale), png_dir: $(png_dir)}
    inputs: {ACTIVE: roadworks/active, DETECTIONS: detections, CONTOURS: contours, IMAGE: camera/image,
             INFO: camera/info, ODOM: odom}
