description: Fusion chain with one-to-one Hungarian matching on width-only IoU, the paper's tracker and grouping - contour projection, matcher, speed-adaptive tracker, aggregation
# Inner nodes are <outer>/projector, <outer>/matcher, <outer>/tracker, <outer>/aggregator; set
# their options from the outer graph as e.g. `matcher.iou_kind: width` or with
# --set fusion/matcher.iou_kind=width.
parameters:
  iou_kind: width            # full: the paper's box IoU; width: horizontal extents only (iou_x)
  assumed_height: 1.60      # m, the paper's upper contour (1.3 m panel + 0.3 m light)
  box_margin: 0.0           # m, contour boxes widened by this on both sides; 0: the paper's
inputs:
  OBJECTS: lidar/objects      # LIDAR_OBJECTS: the ECU scans, vehicle frame
  DETECTIONS: detections      # DETECTIONS: CNN boxes, one packet per scan, stamped with the scan time
  INFO: camera/info           # CAMERA_INFO: calibration; its packet time is the image time
  ODOM: odom                  # ODOMETRY
  ORIGIN: geo/origin          # GEO_ORIGIN: copied into the roadworks for UTM output
outputs:
  CONTOURS: contours          # CONTOUR_BOXES
  MATCHES: matches            # MATCHES
  TRACKED: tracked            # TRACKED_OBJECTS
  ACTIVE: roadworks/active    # ROADWORKS being built, every scan
  FINISHED: roadworks/finished  # ROADWORKS as they finish, and all open ones at the end
nodes:
  - name: projector
    type: projector.contour
    options: {assumed_height: $(assumed_height), box_margin: $(box_margin)}
    inputs: {OBJECTS: lidar/objects, ODOM: odom, INFO: camera/info}
    outputs: {CONTOURS: contours}
  - name: matcher
    type: matcher.hungarian
    options: {iou_kind: $(iou_kind)}
    inputs: {DETECTIONS: detections, CONTOURS: contours}
    outputs: {MATCHES: matches}
  - name: tracker
    type: tracker.speed_adaptive
    inputs: {MATCHES: matches, CONTOURS: contours, ODOM: odom}
    outputs: {TRACKED: tracked}
  - name: aggregator
    type: aggregator.paper
    inputs: {TRACKED: tracked, ODOM: odom, ORIGIN: geo/origin}
    outputs: {ACTIVE: roadworks/active, FINISHED: roadworks/finished}
