// Drawing of one annotated frame: CNN boxes, contour boxes, roadwork areas, ghosts, status bar.
#pragma once

#include <opencv2/core.hpp>

#include <roadwork/messages.h>

namespace roadwork::outputs {

struct AnnotateOptions {
  double near_m = 0.5;         // roadwork areas are cut at this distance in front of the camera
  double fill_alpha = 0.30;    // opacity of roadwork area fills
  bool detections = true;
  bool contours = true;
  bool roadworks = true;
  bool status_bar = true;
};

// What is drawn on a frame; any pointer may be null (that layer is skipped).
struct FrameLayers {
  Timestamp time = 0;
  const Roadworks* active = nullptr;
  const Detections* detections = nullptr;
  const ContourBoxes* contours = nullptr;
  const CameraInfo* camera = nullptr;   // needed for roadwork areas
  const Odometry* odometry = nullptr;   // vehicle pose for roadwork areas (else active's pose)
};

// BGR colour of an object class (grey for unknown ids).
cv::Scalar class_color(int class_id);

// Draws the layers onto `canvas`, which shows the camera image scaled by
// canvas.cols / camera width (pixel coordinates of the layers are scaled to match).
void annotate(cv::Mat& canvas, const FrameLayers& layers, const AnnotateOptions& options);

// The status bar text: time, speed, roadworks with length and depth.
std::string status_text(const FrameLayers& layers);

}  // namespace roadwork::outputs
