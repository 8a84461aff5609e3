// Image <-> cv::Mat without surprises. Include only where OpenCV is linked (RoadworkSDK::opencv).
#pragma once

#include <opencv2/core.hpp>

#include "roadwork/messages.h"
#include "roadwork/status.h"

namespace roadwork {

// A read-only view of the image's pixels (no copy). Valid while the Image lives.
inline cv::Mat image_view(const Image& img) {
  const int type = img.channels() == 1 ? CV_8UC1 : CV_8UC3;
  return cv::Mat(img.height, img.width, type, const_cast<std::uint8_t*>(img.data.data()),
                 static_cast<size_t>(img.step));
}

// Checks that the buffer matches its declared size and encoding.
inline Status check_image(const Image& img) {
  if (img.width <= 0 || img.height <= 0) return Status::invalid("image has no pixels");
  if (img.encoding != "bgr8" && img.encoding != "rgb8" && img.encoding != "mono8")
    return Status::invalid("unsupported image encoding '" + img.encoding + "' (bgr8, rgb8, mono8)");
  const int min_step = img.width * img.channels();
  if (img.step < min_step) return Status::invalid("image step smaller than width x channels");
  if (img.data.size() < static_cast<size_t>(img.step) * static_cast<size_t>(img.height))
    return Status::invalid("image buffer shorter than step x height");
  return Status::ok();
}

// Copies a BGR or grey cv::Mat into an Image.
inline Image image_from_mat(const cv::Mat& m, std::uint64_t sequence = 0) {
  Image img;
  img.width = m.cols;
  img.height = m.rows;
  img.encoding = m.channels() == 1 ? "mono8" : "bgr8";
  img.step = m.cols * m.channels();
  img.sequence = sequence;
  img.data.resize(static_cast<size_t>(img.step) * static_cast<size_t>(img.height));
  cv::Mat dst(img.height, img.width, m.type(), img.data.data(), static_cast<size_t>(img.step));
  m.copyTo(dst);
  return img;
}

}  // namespace roadwork
