// Helpers shared by the detector tests: fixture paths, a deterministic test picture, and the
// comparison of two detection lists.
#pragma once

#include <gtest/gtest.h>

#include <algorithm>
#include <memory>
#include <string>
#include <tuple>

#include <opencv2/imgproc.hpp>
#include <roadwork/opencv.h>

#include "roadwork_yolo/detector.h"

namespace roadwork::test {

inline std::string data_path(const std::string& f) { return std::string(ROADWORK_SOURCE_DIR) + "/tests/detector/data/" + f; }
inline std::string model_path(const std::string& f) { return std::string(ROADWORK_SOURCE_DIR) + "/models/" + f; }
inline std::string build_path(const std::string& f) { return std::string(ROADWORK_BINARY_DIR) + "/tests/detector/" + f; }

// A 1820x940 frame with sky, road and a few red/white/orange shapes (fixed seed).
inline cv::Mat test_picture(int width = 1820, int height = 940) {
  cv::Mat m(height, width, CV_8UC3);
  m.rowRange(0, height / 2).setTo(cv::Scalar(200, 160, 120));
  m.rowRange(height / 2, height).setTo(cv::Scalar(90, 90, 90));
  cv::RNG rng(42);
  for (int i = 0; i < 12; ++i) {
    const int x = rng.uniform(0, width - 60), y = rng.uniform(height / 3, height - 120), w = rng.uniform(8, 120),
              h = rng.uniform(20, 110);
    const cv::Scalar c = i % 3 == 0 ? cv::Scalar(30, 30, 200) : i % 3 == 1 ? cv::Scalar(235, 235, 235) : cv::Scalar(0, 120, 255);
    cv::rectangle(m, cv::Rect(x, y, w, h), c, cv::FILLED);
  }
  cv::Mat noise(m.size(), CV_8UC3);
  rng.fill(noise, cv::RNG::UNIFORM, 0, 120);
  m += noise;
  return m;
}

inline yolo::DetectorConfig config_for(const std::string& model, float threshold = 0.7f) {
  yolo::DetectorConfig c;
  c.model = model;
  c.thresholds = {threshold, threshold, threshold, threshold};
  c.max_detections = 300;
  return c;
}

// Same boxes in the same order (score order), each coordinate within `tol` pixels.
inline void expect_same_detections(const Detections& a, const Detections& b, double tol) {
  ASSERT_EQ(a.items.size(), b.items.size());
  for (std::size_t i = 0; i < a.items.size(); ++i) {
    const auto& x = a.items[i];
    const auto& y = b.items[i];
    EXPECT_EQ(x.class_id, y.class_id) << "box " << i;
    EXPECT_NEAR(x.score, y.score, 1e-4) << "box " << i;
    EXPECT_NEAR(x.box.x0, y.box.x0, tol) << "box " << i;
    EXPECT_NEAR(x.box.y0, y.box.y0, tol) << "box " << i;
    EXPECT_NEAR(x.box.x1, y.box.x1, tol) << "box " << i;
    EXPECT_NEAR(x.box.y1, y.box.y1, tol) << "box " << i;
  }
}

// Decoded candidates before NMS, in anchor order (level, row, column) for either layout.
inline std::vector<yolo::Candidate> candidates(yolo::Detector& d, const cv::Mat& img, float threshold) {
  const cv::Mat blob = yolo::make_input_blob(img, true, d.letterbox_for(img.cols, img.rows));
  std::vector<yolo::Tensor> out;
  const Status s = d.infer(blob, &out);
  EXPECT_TRUE(s.is_ok()) << s.to_string();
  return yolo::decode(out, d.layout(), std::vector<float>(d.layout().num_classes, threshold));
}

inline void expect_same_candidates(const std::vector<yolo::Candidate>& a, const std::vector<yolo::Candidate>& b, double tol) {
  ASSERT_EQ(a.size(), b.size());
  for (std::size_t i = 0; i < a.size(); ++i) {
    EXPECT_EQ(a[i].model_class, b[i].model_class) << "candidate " << i;
    EXPECT_NEAR(a[i].score, b[i].score, 1e-5) << "candidate " << i;
    EXPECT_NEAR(a[i].box.x0, b[i].box.x0, tol) << "candidate " << i;
    EXPECT_NEAR(a[i].box.y0, b[i].box.y0, tol) << "candidate " << i;
    EXPECT_NEAR(a[i].box.x1, b[i].box.x1, tol) << "candidate " << i;
    EXPECT_NEAR(a[i].box.y1, b[i].box.y1, tol) << "candidate " << i;
  }
}

}  // namespace roadwork::test
