#include "roadwork_yolo/letterbox.h"

#include <algorithm>
#include <cmath>
#include <opencv2/dnn.hpp>
#include <opencv2/imgproc.hpp>

namespace roadwork::yolo {

bool parse_resize_mode(const std::string& s, ResizeMode* mode) {
  if (s == "letterbox") *mode = ResizeMode::kLetterbox;
  else if (s == "stretch") *mode = ResizeMode::kStretch;
  else return false;
  return true;
}

Letterbox make_letterbox(int src_width, int src_height, int input_width, int input_height, ResizeMode mode) {
  Letterbox lb;
  lb.src_width = src_width;
  lb.src_height = src_height;
  lb.input_width = input_width;
  lb.input_height = input_height;
  if (mode == ResizeMode::kStretch) {
    lb.resized_width = input_width;
    lb.resized_height = input_height;
  } else {
    const double s = std::min(static_cast<double>(input_width) / src_width, static_cast<double>(input_height) / src_height);
    // Python's round() on the same double: ties never occur for real image sizes.
    lb.resized_width = std::min(input_width, static_cast<int>(std::lround(src_width * s)));
    lb.resized_height = std::min(input_height, static_cast<int>(std::lround(src_height * s)));
    lb.pad_x = (input_width - lb.resized_width) / 2;
    lb.pad_y = (input_height - lb.resized_height) / 2;
  }
  lb.scale_x = static_cast<double>(lb.resized_width) / src_width;
  lb.scale_y = static_cast<double>(lb.resized_height) / src_height;
  return lb;
}

Box Letterbox::to_input(const Box& b) const {
  return Box{b.x0 * scale_x + pad_x, b.y0 * scale_y + pad_y, b.x1 * scale_x + pad_x, b.y1 * scale_y + pad_y};
}

Box Letterbox::to_source(const Box& b) const {
  auto cx = [&](double x) { return std::clamp((x - pad_x) / scale_x, 0.0, static_cast<double>(src_width)); };
  auto cy = [&](double y) { return std::clamp((y - pad_y) / scale_y, 0.0, static_cast<double>(src_height)); };
  return Box{cx(b.x0), cy(b.y0), cx(b.x1), cy(b.y1)};
}

cv::Mat make_input_blob(const cv::Mat& image, bool is_bgr, const Letterbox& lb) {
  cv::Mat canvas(lb.input_height, lb.input_width, CV_8UC3, cv::Scalar::all(kPadValue));
  cv::Mat roi = canvas(cv::Rect(lb.pad_x, lb.pad_y, lb.resized_width, lb.resized_height));
  if (image.cols == lb.resized_width && image.rows == lb.resized_height) image.copyTo(roi);
  else cv::resize(image, roi, roi.size(), 0, 0, cv::INTER_AREA);
  return cv::dnn::blobFromImage(canvas, 1.0 / 255.0, cv::Size(), cv::Scalar(), /*swapRB=*/is_bgr, /*crop=*/false, CV_32F);
}

}  // namespace roadwork::yolo
