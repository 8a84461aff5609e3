// detector.yolo_torch: same boxes as the OpenCV backend for the same weights, clear errors.
#include <gtest/gtest.h>

#include <fstream>

#include <opencv2/imgcodecs.hpp>

#include "detector_test_util.h"
#include "roadwork_yolo/opencv_backend.h"
#include "torch_backend.h"

namespace roadwork::test {
namespace {

Detections run(std::unique_ptr<yolo::Backend> backend, const std::string& model, const cv::Mat& img, float thr) {
  yolo::Detector d;
  Status s = d.open(config_for(model, thr), std::move(backend));
  EXPECT_TRUE(s.is_ok()) << s.to_string();
  Detections out;
  s = d.detect_mat(img, &out);
  EXPECT_TRUE(s.is_ok()) << s.to_string();
  return out;
}

TEST(Torch, SameCandidatesAsOpenCvForTheSameWeights) {
  const cv::Mat img = test_picture();
  yolo::Detector t, o;
  ASSERT_TRUE(t.open(config_for(data_path("tiny.torchscript.pt")), std::make_unique<yolo::TorchBackend>()).is_ok());
  ASSERT_TRUE(o.open(config_for(data_path("tiny_raw.onnx")), std::make_unique<yolo::OpenCvBackend>()).is_ok());
  const auto a = candidates(t, img, 0.6f);
  ASSERT_GT(a.size(), 100u);
  expect_same_candidates(a, candidates(o, img, 0.6f), 1e-3);
}

TEST(Torch, SameRawMapsAsOpenCv) {
  yolo::Detector t, o;
  ASSERT_TRUE(t.open(config_for(data_path("tiny.torchscript.pt")), std::make_unique<yolo::TorchBackend>()).is_ok());
  ASSERT_TRUE(o.open(config_for(data_path("tiny_raw.onnx")), std::make_unique<yolo::OpenCvBackend>()).is_ok());
  const cv::Mat blob = yolo::make_input_blob(test_picture(), true, t.letterbox_for(1820, 940));
  std::vector<yolo::Tensor> a, b;
  ASSERT_TRUE(t.infer(blob, &a).is_ok());
  ASSERT_TRUE(o.infer(blob, &b).is_ok());
  ASSERT_EQ(a.size(), 3u);
  ASSERT_EQ(b.size(), 3u);
  ASSERT_EQ(t.layout().strides, o.layout().strides);
  for (int k = 0; k < 3; ++k) {
    const auto& x = a[t.layout().order[k]];
    const auto& y = b[o.layout().order[k]];
    ASSERT_EQ(x.shape, y.shape);
    float worst = 0.0f;
    for (std::size_t i = 0; i < x.size(); ++i) worst = std::max(worst, std::abs(x.data[i] - y.data[i]));
    EXPECT_LT(worst, 1e-4f) << "map " << k;
  }
}

TEST(Torch, NamesComeFromTheExtraFiles) {
  yolo::Detector d;
  ASSERT_TRUE(d.open(config_for(data_path("tiny.torchscript.pt")), std::make_unique<yolo::TorchBackend>()).is_ok());
  EXPECT_EQ(d.layout().layout, yolo::Layout::kRawMaps);
  ASSERT_EQ(d.model_class_names().size(), 4u);
  EXPECT_EQ(d.model_class_names()[3], "panel_pass_right");
}

TEST(Torch, ShippedModelGivesTheSameBoxesAsTheOnnxExport) {
  const cv::Mat img = cv::imread(data_path("sim_frame.jpg"));
  ASSERT_FALSE(img.empty());
  const Detections t = run(std::make_unique<yolo::TorchBackend>(), model_path("roadwork_yolo.torchscript.pt"), img, 0.05f);
  const Detections o = run(std::make_unique<yolo::OpenCvBackend>(), model_path("roadwork_yolo.onnx"), img, 0.05f);
  ASSERT_GT(t.items.size(), 3u);
  expect_same_detections(t, o, 1e-3);
}

TEST(Torch, BadFilesAreClearErrors) {
  yolo::Detector d;
  Status s = d.open(config_for(build_path("missing.pt")), std::make_unique<yolo::TorchBackend>());
  EXPECT_EQ(s.code(), StatusCode::kNotFound);
  const std::string path = build_path("not_torchscript.pt");
  std::ofstream(path) << "not a zip archive";
  s = d.open(config_for(path), std::make_unique<yolo::TorchBackend>());
  EXPECT_EQ(s.code(), StatusCode::kInvalidArgument);
  EXPECT_NE(s.message().find("TorchScript"), std::string::npos) << s.message();
  EXPECT_EQ(s.message().find("Exception raised from"), std::string::npos) << "backtrace leaked into the message";
}

}  // namespace
}  // namespace roadwork::test
