// detector.yolo_opencv and the shared YOLO code: letterbox, names, ONNX metadata, both output
// layouts, the Ultralytics conversion, bad models and bad images, the node's firing behaviour.
#include <gtest/gtest.h>

#include <algorithm>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <sstream>

#include <opencv2/imgcodecs.hpp>

#include <roadwork/testing.h>

#include "detector_test_util.h"
#include "fake_context.h"
#include "roadwork_yolo/class_names.h"
#include "roadwork_yolo/onnx_info.h"
#include "roadwork_yolo/opencv_backend.h"

namespace roadwork::test {
namespace {

using yolo::Detector;
using yolo::OpenCvBackend;

Status open_detector(Detector& d, const yolo::DetectorConfig& cfg) { return d.open(cfg, std::make_unique<OpenCvBackend>()); }

Detections detect(const std::string& model, const cv::Mat& img, float threshold = 0.7f) {
  Detector d;
  Status s = open_detector(d, config_for(model, threshold));
  EXPECT_TRUE(s.is_ok()) << s.to_string();
  Detections out;
  s = d.detect_mat(img, &out);
  EXPECT_TRUE(s.is_ok()) << s.to_string();
  return out;
}

std::string write_temp(const std::string& name, const std::string& bytes) {
  const std::string path = build_path(name);
  std::ofstream(path, std::ios::binary) << bytes;
  return path;
}

std::string read_all(const std::string& path) {
  std::ifstream f(path, std::ios::binary);
  std::stringstream ss;
  ss << f.rdbuf();
  return ss.str();
}

// ----------------------------------------------------------------------------- letterbox

TEST(Letterbox, CameraFrameToNetworkInput) {
  const auto lb = yolo::make_letterbox(1820, 940, 640, 352, yolo::ResizeMode::kLetterbox);
  EXPECT_EQ(lb.resized_width, 640);
  EXPECT_EQ(lb.resized_height, 331);  // 940 * 640 / 1820 = 330.5 -> 331
  EXPECT_EQ(lb.pad_x, 0);
  EXPECT_EQ(lb.pad_y, 10);
  const Box src{100.0, 200.0, 400.0, 700.0};
  const Box in = lb.to_input(src);
  EXPECT_NEAR(in.x0, 100.0 * 640 / 1820, 1e-9);
  EXPECT_NEAR(in.y0, 200.0 * 331 / 940 + 10, 1e-9);
  const Box back = lb.to_source(in);
  EXPECT_NEAR(back.x0, src.x0, 1e-9);
  EXPECT_NEAR(back.y0, src.y0, 1e-9);
  EXPECT_NEAR(back.x1, src.x1, 1e-9);
  EXPECT_NEAR(back.y1, src.y1, 1e-9);
  // boxes reaching into the padding are clipped to the source image
  const Box pad = lb.to_source(Box{-5, 0, 700, 352});
  EXPECT_DOUBLE_EQ(pad.x0, 0.0);
  EXPECT_DOUBLE_EQ(pad.y0, 0.0);
  EXPECT_DOUBLE_EQ(pad.x1, 1820.0);
  EXPECT_DOUBLE_EQ(pad.y1, 940.0);
}

TEST(Letterbox, PillarboxAndStretch) {
  const auto lb = yolo::make_letterbox(1000, 1000, 640, 352, yolo::ResizeMode::kLetterbox);
  EXPECT_EQ(lb.resized_width, 352);
  EXPECT_EQ(lb.pad_x, 144);
  EXPECT_EQ(lb.pad_y, 0);
  const Box b = lb.to_source(lb.to_input(Box{10, 20, 30, 40}));
  EXPECT_NEAR(b.x0, 10, 1e-9);
  EXPECT_NEAR(b.y1, 40, 1e-9);
  const auto st = yolo::make_letterbox(1820, 940, 640, 352, yolo::ResizeMode::kStretch);
  EXPECT_EQ(st.pad_x + st.pad_y, 0);
  EXPECT_NEAR(st.scale_x, 640.0 / 1820, 1e-12);
  EXPECT_NEAR(st.scale_y, 352.0 / 940, 1e-12);
  const Box s = st.to_source(Box{320, 176, 640, 352});
  EXPECT_NEAR(s.x0, 910, 1e-9);
  EXPECT_NEAR(s.y0, 470, 1e-9);
}

TEST(Letterbox, BlobIsRgbUnitRangeWithGreyPadding) {
  cv::Mat blue(940, 1820, CV_8UC3, cv::Scalar(255, 0, 0));
  const auto lb = yolo::make_letterbox(1820, 940, 640, 352, yolo::ResizeMode::kLetterbox);
  const cv::Mat blob = yolo::make_input_blob(blue, true, lb);
  ASSERT_EQ(blob.dims, 4);
  EXPECT_EQ(blob.size[1], 3);
  EXPECT_EQ(blob.size[2], 352);
  EXPECT_EQ(blob.size[3], 640);
  const float* p = blob.ptr<float>();
  const int plane = 352 * 640;
  const int inside = 100 * 640 + 50, padding = 3 * 640 + 50;  // row 100 is image, row 3 padding
  EXPECT_FLOAT_EQ(p[0 * plane + inside], 0.0f);  // R
  EXPECT_FLOAT_EQ(p[2 * plane + inside], 1.0f);  // B
  EXPECT_NEAR(p[0 * plane + padding], 114.0f / 255.0f, 1e-6);
}

// ----------------------------------------------------------------------------- names, metadata

TEST(ClassNames, UltralyticsDictListAndJson) {
  std::vector<std::string> n;
  ASSERT_TRUE(yolo::parse_names("{0: 'barrier', 1: 'traffic_cone', 2: 'panel_pass_left', 3: 'panel_pass_right'}", &n).is_ok());
  ASSERT_EQ(n.size(), 4u);
  EXPECT_EQ(n[3], "panel_pass_right");
  ASSERT_TRUE(yolo::parse_names("['a', \"b\"]", &n).is_ok());
  EXPECT_EQ(n, (std::vector<std::string>{"a", "b"}));
  ASSERT_TRUE(yolo::parse_names("{\"0\": \"x\", \"1\": \"y\"}", &n).is_ok());
  EXPECT_EQ(n[1], "y");
  EXPECT_FALSE(yolo::parse_names("{0: 'a', 2: 'b'}", &n).is_ok());
  EXPECT_FALSE(yolo::parse_names("barrier", &n).is_ok());
  EXPECT_FALSE(yolo::parse_names("{0: 'a',", &n).is_ok());
  EXPECT_FALSE(yolo::parse_names("{99999999999999999999: 'a'}", &n).is_ok());  // no overflow, no throw
}

TEST(ClassNames, MapToObjectClasses) {
  EXPECT_EQ(yolo::object_class_for_name("barrier"), kBarrier);
  EXPECT_EQ(yolo::object_class_for_name("Traffic Cone"), kTrafficCone);
  EXPECT_EQ(yolo::object_class_for_name("vertical-panel-pass-left"), kPanelPassLeft);
  EXPECT_EQ(yolo::object_class_for_name("pass_right"), kPanelPassRight);
  EXPECT_EQ(yolo::object_class_for_name("person"), -1);
}

TEST(OnnxInfo, ReadsMetadataAndShapes) {
  yolo::OnnxInfo info;
  ASSERT_TRUE(yolo::read_onnx_info(data_path("tiny.onnx"), &info).is_ok());
  EXPECT_GE(info.ir_version, 7);
  EXPECT_EQ(info.opset, 12);
  EXPECT_GT(info.node_count, 50u);
  ASSERT_EQ(info.inputs.size(), 1u);
  EXPECT_EQ(info.inputs[0].name, "images");
  EXPECT_EQ(info.inputs[0].dims, (std::vector<std::int64_t>{1, 3, 352, 640}));
  ASSERT_EQ(info.outputs.size(), 1u);
  EXPECT_EQ(info.outputs[0].dims, (std::vector<std::int64_t>{1, 8, 4620}));
  EXPECT_EQ(info.metadata.at("names"), "{0: 'barrier', 1: 'traffic_cone', 2: 'panel_pass_left', 3: 'panel_pass_right'}");
  EXPECT_EQ(info.metadata.at("imgsz"), "[352, 640]");

  ASSERT_TRUE(yolo::read_onnx_info(data_path("tiny_ultralytics.onnx"), &info).is_ok());
  EXPECT_EQ(info.inputs[0].dims[0], -1);  // symbolic batch
}

TEST(OnnxInfo, RejectsBrokenFiles) {
  yolo::OnnxInfo info;
  EXPECT_EQ(yolo::read_onnx_info(build_path("does_not_exist.onnx"), &info).code(), StatusCode::kNotFound);
  const std::string bytes = read_all(data_path("tiny.onnx"));
  Status s = yolo::parse_onnx_info(bytes.substr(0, bytes.size() / 2), &info);
  EXPECT_FALSE(s.is_ok());
  EXPECT_NE(s.message().find("truncated"), std::string::npos) << s.message();
  EXPECT_FALSE(yolo::parse_onnx_info("this is a text file, not a model\n", &info).is_ok());
  EXPECT_FALSE(yolo::parse_onnx_info(std::string("\xff\xd8\xff\xe0\x00\x10JFIF", 10), &info).is_ok());
  EXPECT_FALSE(yolo::parse_onnx_info("", &info).is_ok());
}

// ----------------------------------------------------------------------------- layouts

TEST(Layout, BothFormsAreRecognised) {
  Detector dec, raw;
  ASSERT_TRUE(open_detector(dec, config_for(data_path("tiny.onnx"))).is_ok());
  EXPECT_EQ(dec.layout().layout, yolo::Layout::kDecoded);
  EXPECT_EQ(dec.layout().num_classes, 4);
  ASSERT_TRUE(open_detector(raw, config_for(data_path("tiny_raw.onnx"))).is_ok());
  EXPECT_EQ(raw.layout().layout, yolo::Layout::kRawMaps);
  EXPECT_EQ(raw.layout().num_classes, 4);
  EXPECT_EQ(raw.model_class_names()[2], "panel_pass_left");
  EXPECT_EQ(raw.class_map(), (std::vector<int>{0, 1, 2, 3}));
}

// One map [1, 64+1, H/s, W/s] per stride, handed over in the given order; one anchor per level
// (cell x 3, y 2) carries a box of distance ~2 on every side with score sigmoid(3).
struct RawMaps {
  std::vector<std::vector<float>> store;
  std::vector<yolo::Tensor> maps;
};

RawMaps raw_maps(const std::vector<int>& strides, int w, int h) {
  RawMaps r;
  r.store.reserve(strides.size());
  for (int s : strides) {
    const int gh = h / s, gw = w / s, hw = gh * gw;
    auto& v = r.store.emplace_back(static_cast<std::size_t>(65) * hw, -10.0f);
    const int a = 2 * gw + 3;
    for (int side = 0; side < 4; ++side) v[static_cast<std::size_t>(side * 16 + 2) * hw + a] = 10.0f;
    v[static_cast<std::size_t>(64) * hw + a] = 3.0f;
    yolo::Tensor t;
    t.shape = {1, 65, gh, gw};
    t.data = v.data();
    r.maps.push_back(t);
  }
  return r;
}

TEST(Layout, RawMapsInAnyOrderDecodeTheSame) {
  const int w = 640, h = 352;
  // The YOLOv8 levels, the embedded model's 4/8/16 and the P2 variant's four levels, shuffled.
  const std::vector<std::vector<int>> handed = {{32, 8, 16}, {16, 4, 8}, {8, 32, 4, 16}};
  const std::vector<std::vector<int>> order = {{1, 2, 0}, {1, 2, 0}, {2, 0, 3, 1}};
  for (std::size_t n = 0; n < handed.size(); ++n) {
    SCOPED_TRACE("strides handed over as " + ::testing::PrintToString(handed[n]));
    const RawMaps r = raw_maps(handed[n], w, h);
    yolo::OutputLayout l;
    ASSERT_TRUE(yolo::detect_layout(r.maps, w, h, &l).is_ok());
    EXPECT_EQ(l.layout, yolo::Layout::kRawMaps);
    EXPECT_EQ(l.num_classes, 1);
    EXPECT_EQ(l.order, order[n]);
    std::vector<int> sorted = handed[n];
    std::sort(sorted.begin(), sorted.end());
    EXPECT_EQ(l.strides, sorted);
    auto c = yolo::decode(r.maps, l, {0.5f});
    ASSERT_EQ(c.size(), sorted.size());
    std::sort(c.begin(), c.end(), [](const auto& a, const auto& b) { return a.box.width() < b.box.width(); });
    const double d = 2.0 - 1e-3;  // softmax expectation of a near one-hot bin 2
    for (std::size_t i = 0; i < c.size(); ++i) {
      const double s = sorted[i];
      EXPECT_NEAR(c[i].score, 1.0 / (1.0 + std::exp(-3.0)), 1e-6);
      EXPECT_NEAR(c[i].box.x0, (3.5 - 2.0) * s, 0.01 * s);
      EXPECT_NEAR(c[i].box.width(), 2 * d * s, 0.01 * s);
      EXPECT_NEAR(c[i].box.center().y(), 2.5 * s, 1e-4);
    }
  }
}

TEST(Layout, RawMapsOnTheSameOrOnNoStrideGridAreRejected) {
  const int w = 640, h = 352;
  yolo::OutputLayout l;
  const RawMaps twice = raw_maps({8, 16, 16}, w, h);
  Status s = yolo::detect_layout(twice.maps, w, h, &l);
  EXPECT_EQ(s.code(), StatusCode::kInvalidArgument);
  EXPECT_NE(s.message().find("two maps on the stride-16 grid"), std::string::npos) << s.message();
  RawMaps odd = raw_maps({8, 16, 32}, w, h);
  odd.maps[2].shape = {1, 65, 11, 21};
  s = yolo::detect_layout(odd.maps, w, h, &l);
  EXPECT_EQ(s.code(), StatusCode::kInvalidArgument);
  EXPECT_NE(s.message().find("map [1, 65, 11, 21] is the grid of no stride"), std::string::npos) << s.message();
}

TEST(Layout, DecodedAnchorCountMustBeThatOfAKnownLevelSet) {
  const int w = 640, h = 352;
  for (int n : {4620, 18480, 18700, 4670}) {  // 8/16/32, 4/8/16, 4/8/16/32, 8/16/32/64
    std::vector<float> v(static_cast<std::size_t>(5) * n, 0.0f);
    yolo::Tensor t;
    t.shape = {1, 5, n};
    t.data = v.data();
    yolo::OutputLayout l;
    EXPECT_TRUE(yolo::detect_layout({t}, w, h, &l).is_ok()) << n;
    EXPECT_EQ(l.num_classes, 1);
  }
  std::vector<float> v(static_cast<std::size_t>(5) * 4000, 0.0f);
  yolo::Tensor t;
  t.shape = {1, 5, 4000};
  t.data = v.data();
  yolo::OutputLayout l;
  const Status s = yolo::detect_layout({t}, w, h, &l);
  EXPECT_EQ(s.code(), StatusCode::kInvalidArgument);
  EXPECT_NE(s.message().find("N = 4620 for strides 8/16/32, 18480 for strides 4/8/16"), std::string::npos) << s.message();
}

std::vector<yolo::Candidate> candidates_of(const std::string& model, const cv::Mat& img, float thr) {
  Detector d;
  Status s = open_detector(d, config_for(model, thr));
  EXPECT_TRUE(s.is_ok()) << s.to_string();
  return candidates(d, img, thr);
}

// The fixture weights at strides 8/16/32 (tiny) and 4/8/16 (tiny_p2).
const char* const kFixtureStems[] = {"tiny", "tiny_p2"};

TEST(Layout, DecodedAndRawExportsDecodeTheSameCandidates) {
  const cv::Mat img = test_picture();
  for (const std::string stem : kFixtureStems) {
    SCOPED_TRACE(stem);
    const auto a = candidates_of(data_path(stem + ".onnx"), img, 0.6f);
    const auto b = candidates_of(data_path(stem + "_raw.onnx"), img, 0.6f);
    ASSERT_GT(a.size(), 100u) << "the fixture model should produce many candidates";
    expect_same_candidates(a, b, 1e-3);
  }
}

std::string convert_ultralytics(const std::string& src, const std::string& dst) {
  std::remove(dst.c_str());
  const std::string cmd = "/usr/bin/python3 " + std::string(ROADWORK_SOURCE_DIR) + "/tools/detector/convert_ultralytics.py " +
                          src + " " + dst + " > /dev/null";
  EXPECT_EQ(std::system(cmd.c_str()), 0) << cmd;
  return dst;
}

TEST(Layout, ConvertedUltralyticsExportDecodesLikeTheRawExport) {
  // The project's converter turns the Ultralytics-style export of the fixture weights into raw maps.
  const cv::Mat img = test_picture();
  for (const std::string stem : kFixtureStems) {
    SCOPED_TRACE(stem);
    const std::string converted = convert_ultralytics(data_path(stem + "_ultralytics.onnx"), build_path(stem + "_converted.onnx"));
    const auto a = candidates_of(data_path(stem + "_raw.onnx"), img, 0.6f);
    const auto b = candidates_of(converted, img, 0.6f);
    ASSERT_GT(a.size(), 100u);
    expect_same_candidates(a, b, 1e-3);
  }
}

// ----------------------------------------------------------------------------- bring your own YOLO
// YOLOv8n- and YOLO11n-sized networks (tools/detector/rwdet/yolo_family.py, random weights with
// unit-spread activations) exported as Ultralytics exports them and converted by the tool: through
// the plugin, on a render and on a real photograph, the candidates and the final detections must
// be PyTorch's. The reference comes from PyTorch on the plugin's own input blob.

std::vector<float> read_floats(const std::string& path) {
  const std::string bytes = read_all(path);
  std::vector<float> v(bytes.size() / sizeof(float));
  std::memcpy(v.data(), bytes.data(), v.size() * sizeof(float));
  return v;
}

struct TorchReference {
  yolo::Tensor tensor;  // [1, 4 + nc, N], owning its values
  yolo::OutputLayout layout;
};

class ByoYolo : public ::testing::TestWithParam<std::string> {
 protected:
  // Exports the family once per test, with PyTorch's outputs for the blobs of `images`.
  void export_with_references(const std::vector<cv::Mat>& images) {
    // One folder per test: CTest runs the cases of one family side by side.
    std::string test = ::testing::UnitTest::GetInstance()->current_test_info()->name();
    std::replace(test.begin(), test.end(), '/', '_');
    dir_ = build_path("byo_" + GetParam() + "_" + test);
    ASSERT_EQ(std::system(("rm -rf " + dir_ + " && mkdir -p " + dir_).c_str()), 0);
    std::string blobs;
    for (std::size_t i = 0; i < images.size(); ++i) {
      const auto l = yolo::make_letterbox(images[i].cols, images[i].rows, 640, 352, yolo::ResizeMode::kLetterbox);
      const cv::Mat blob = yolo::make_input_blob(images[i], true, l);
      const std::string path = dir_ + "/blob" + std::to_string(i) + ".f32";
      std::ofstream(path, std::ios::binary).write(reinterpret_cast<const char*>(blob.ptr<float>()),
                                                  static_cast<std::streamsize>(blob.total() * sizeof(float)));
      blobs += " " + path;
    }
    const std::string cmd = "/usr/bin/python3 " + std::string(ROADWORK_SOURCE_DIR) + "/tools/detector/make_yolo_family.py --family " +
                            GetParam() + " --scale n --out " + dir_ + " --reference" + blobs + " > " + dir_ + "/export.log 2>&1";
    ASSERT_EQ(std::system(cmd.c_str()), 0) << cmd << "\n" << read_all(dir_ + "/export.log");
  }
  std::string exported() const { return dir_ + "/" + GetParam() + "n.onnx"; }
  TorchReference reference(std::size_t i) const {
    TorchReference r;
    auto values = std::make_shared<std::vector<float>>(read_floats(dir_ + "/blob" + std::to_string(i) + ".f32.torch.f32"));
    r.tensor.shape = {1, 8, static_cast<int>(values->size() / 8)};
    r.tensor.data = values->data();
    r.tensor.owner = values;
    EXPECT_TRUE(yolo::detect_layout({r.tensor}, 640, 352, &r.layout).is_ok());
    return r;
  }
  std::string dir_;
};

TEST_P(ByoYolo, ConvertedExportGivesPyTorchsBoxesThroughThePlugin) {
  const std::vector<cv::Mat> images = {cv::imread(data_path("sim_frame.jpg")), cv::imread(data_path("real_cone.jpg"))};
  ASSERT_FALSE(images[0].empty());
  ASSERT_FALSE(images[1].empty());
  export_with_references(images);
  const std::string converted = convert_ultralytics(exported(), dir_ + "/converted.onnx");
  const float thr = 0.5f;
  for (std::size_t i = 0; i < images.size(); ++i) {
    SCOPED_TRACE(i == 0 ? "render" : "real photograph");
    Detector d;
    yolo::DetectorConfig cfg = config_for(converted, thr);
    cfg.image_width = cfg.image_height = 0;
    ASSERT_TRUE(open_detector(d, cfg).is_ok());
    EXPECT_EQ(d.layout().layout, yolo::Layout::kRawMaps);
    const TorchReference ref = reference(i);
    const auto want = yolo::decode({ref.tensor}, ref.layout, std::vector<float>(4, thr));
    const auto got = candidates(d, images[i], thr);
    ASSERT_GT(want.size(), 20u) << "the network should give many candidates above " << thr;
    expect_same_candidates(want, got, 0.1);
    // Whole detection lists: PyTorch's candidates through the plugin's NMS and letterbox, against the plugin.
    const auto lb = d.letterbox_for(images[i].cols, images[i].rows);
    Detections expected;
    for (const auto& k : yolo::nms_per_class(want, cfg.nms_iou, cfg.max_detections)) {
      Detection det;
      det.class_id = d.class_map()[k.model_class];
      det.score = k.score;
      det.box = lb.to_source(k.box);
      if (det.box.valid()) expected.items.push_back(det);
    }
    Detections out;
    ASSERT_TRUE(d.detect_mat(images[i], &out).is_ok());
    ASSERT_GT(out.items.size(), 3u);
    expect_same_detections(expected, out, 0.1 * images[i].cols / 640.0);
  }
}

TEST_P(ByoYolo, UnconvertedExportIsRefusedWithTheRealCause) {
  export_with_references({test_picture()});
  Detector d;
  const Status s = open_detector(d, config_for(exported()));
  ASSERT_FALSE(s.is_ok());
  if (GetParam() == "yolo11") {
    // The attention: refused before OpenCV could run it wrongly.
    EXPECT_NE(s.message().find("would compute this graph wrongly"), std::string::npos) << s.message();
    EXPECT_NE(s.message().find("Mul '/model/b10/m/m.0/attn/Mul' after MatMul"), std::string::npos) << s.message();
  } else {
    EXPECT_NE(s.message().find("known OpenCV 4.6 limitation with the Ultralytics Detect-head decode"), std::string::npos)
        << s.message();
  }
  EXPECT_NE(s.message().find("convert_ultralytics.py"), std::string::npos) << s.message();
}

INSTANTIATE_TEST_SUITE_P(Families, ByoYolo, ::testing::Values("yolov8", "yolo11"));

// The trained model in models/, shipped in all forms: whole detection lists must agree.
TEST(ShippedModel, LoadsThroughThePluginWithMetadata) {
  Detector d;
  Status s = open_detector(d, config_for(model_path("roadwork_yolo.onnx")));
  ASSERT_TRUE(s.is_ok()) << s.to_string();
  EXPECT_EQ(d.layout().layout, yolo::Layout::kDecoded);
  EXPECT_EQ(d.model_class_names(), (std::vector<std::string>{"barrier", "traffic_cone", "panel_pass_left", "panel_pass_right"}));
  EXPECT_EQ(d.model_info().metadata.at("imgsz"), "[352, 640]");
  yolo::OnnxInfo info;
  ASSERT_TRUE(yolo::read_onnx_info(model_path("roadwork_yolo.onnx"), &info).is_ok());
  EXPECT_EQ(info.inputs[0].dims, (std::vector<std::int64_t>{1, 3, 352, 640}));
}

TEST(ShippedModel, DecodedRawAndConvertedFormsGiveTheSameBoxes) {
  const cv::Mat img = cv::imread(data_path("sim_frame.jpg"));
  ASSERT_FALSE(img.empty());
  const Detections a = detect(model_path("roadwork_yolo.onnx"), img, 0.05f);
  const Detections b = detect(model_path("roadwork_yolo_raw.onnx"), img, 0.05f);
  const std::string converted = convert_ultralytics(model_path("roadwork_yolo_ultralytics.onnx"), build_path("shipped_converted.onnx"));
  const Detections c = detect(converted, img, 0.05f);
  ASSERT_GT(a.items.size(), 3u);
  expect_same_detections(a, b, 1e-3);
  expect_same_detections(b, c, 1e-3);
}

TEST(Layout, UnconvertedUltralyticsExportIsRejectedWithAHint) {
  Detector d;
  Status s = open_detector(d, config_for(data_path("tiny_ultralytics.onnx")));
  ASSERT_FALSE(s.is_ok());
  EXPECT_NE(s.message().find("convert_ultralytics.py"), std::string::npos) << s.message();
}

TEST(Layout, OutputsFittingNoLayoutAreRejectedWithShapes) {
  Detector d;
  Status s = open_detector(d, config_for(data_path("not_yolo.onnx")));
  ASSERT_FALSE(s.is_ok());
  EXPECT_EQ(s.code(), StatusCode::kInvalidArgument);
  EXPECT_NE(s.message().find("[1, 4]"), std::string::npos) << s.message();
  EXPECT_NE(s.message().find("fit no known YOLO layout"), std::string::npos) << s.message();
}

// ----------------------------------------------------------------------------- bad models

TEST(BadModel, MissingFile) {
  Detector d;
  Status s = open_detector(d, config_for(build_path("nope.onnx")));
  EXPECT_EQ(s.code(), StatusCode::kNotFound);
  EXPECT_NE(s.message().find("nope.onnx"), std::string::npos);
}

TEST(BadModel, TruncatedFile) {
  const std::string bytes = read_all(data_path("tiny.onnx"));
  const std::string path = write_temp("truncated.onnx", bytes.substr(0, bytes.size() * 2 / 3));
  Detector d;
  Status s = open_detector(d, config_for(path));
  EXPECT_EQ(s.code(), StatusCode::kInvalidArgument);
  EXPECT_NE(s.message().find("truncated"), std::string::npos) << s.message();
}

TEST(BadModel, NotAnOnnxFile) {
  const std::string path = write_temp("text.onnx", "model: roadwork\nlayers: 3\n");
  Detector d;
  Status s = open_detector(d, config_for(path));
  EXPECT_EQ(s.code(), StatusCode::kInvalidArgument);
  EXPECT_NE(s.message().find("ONNX"), std::string::npos) << s.message();
}

TEST(BadModel, ClassCountMismatchWithMetadata) {
  Detector d;
  Status s = open_detector(d, config_for(data_path("tiny_names3.onnx")));
  ASSERT_FALSE(s.is_ok());
  EXPECT_NE(s.message().find("4 classes"), std::string::npos) << s.message();
  EXPECT_NE(s.message().find("lists 3"), std::string::npos) << s.message();
  EXPECT_NE(s.message().find("[1, 8, 4620]"), std::string::npos) << s.message();
}

TEST(BadModel, ClassCountMismatchWithOption) {
  auto cfg = config_for(data_path("tiny_raw.onnx"));
  cfg.class_names = {"barrier", "traffic_cone", "panel_pass_left", "panel_pass_right", "sign"};
  Detector d;
  Status s = open_detector(d, cfg);
  ASSERT_FALSE(s.is_ok());
  EXPECT_NE(s.message().find("option class_names lists 5"), std::string::npos) << s.message();
}

TEST(BadModel, InputSizeDiffersFromOptions) {
  auto cfg = config_for(data_path("tiny.onnx"));
  cfg.input_width = 640;
  cfg.input_height = 640;
  Detector d;
  Status s = open_detector(d, cfg);
  ASSERT_FALSE(s.is_ok());
  EXPECT_NE(s.message().find("640x352"), std::string::npos) << s.message();
}

TEST(Classes, UnknownNamesAreDroppedAndOtherNamesRemapped) {
  auto cfg = config_for(data_path("tiny_raw.onnx"), 0.6f);
  Detector all;
  ASSERT_TRUE(open_detector(all, cfg).is_ok());
  cfg.class_names = {"pass_right", "person", "cone", "barricade"};
  Detector remapped;
  ASSERT_TRUE(open_detector(remapped, cfg).is_ok());
  EXPECT_EQ(remapped.class_map(), (std::vector<int>{kPanelPassRight, -1, kTrafficCone, kBarrier}));
  const cv::Mat img = test_picture();
  Detections a, b;
  ASSERT_TRUE(all.detect_mat(img, &a).is_ok());
  ASSERT_TRUE(remapped.detect_mat(img, &b).is_ok());
  const int model_class1 = static_cast<int>(std::count_if(a.items.begin(), a.items.end(), [](const auto& d) { return d.class_id == 1; }));
  EXPECT_EQ(b.items.size(), a.items.size() - model_class1);
  for (const auto& d : b.items) EXPECT_EQ(d.label, class_name(d.class_id));
}

// ----------------------------------------------------------------------------- thresholds, images

TEST(Thresholds, PerClassThresholdsApply) {
  auto cfg = config_for(data_path("tiny_raw.onnx"), 0.55f);
  cfg.thresholds[kBarrier] = 0.99f;
  Detector d;
  ASSERT_TRUE(open_detector(d, cfg).is_ok());
  Detections out;
  ASSERT_TRUE(d.detect_mat(test_picture(), &out).is_ok());
  ASSERT_FALSE(out.items.empty());
  for (const auto& x : out.items) {
    EXPECT_NE(x.class_id, kBarrier);
    EXPECT_GE(x.score, 0.55f);
  }
}

TEST(BadImage, WrongSizeAndChannelsAreClearErrors) {
  Detector d;
  ASSERT_TRUE(open_detector(d, config_for(data_path("tiny.onnx"))).is_ok());
  Detections out;
  Image small = image_from_mat(cv::Mat(100, 200, CV_8UC3, cv::Scalar::all(0)));
  Status s = d.detect(small, &out);
  EXPECT_EQ(s.code(), StatusCode::kOutOfRange);
  EXPECT_EQ(s.port(), "IMAGE");
  EXPECT_NE(s.message().find("200x100, expected 1820x940"), std::string::npos) << s.message();

  Image grey = image_from_mat(cv::Mat(940, 1820, CV_8UC1, cv::Scalar::all(0)));
  s = d.detect(grey, &out);
  EXPECT_EQ(s.code(), StatusCode::kOutOfRange);
  EXPECT_NE(s.message().find("3-channel"), std::string::npos) << s.message();

  Image broken = image_from_mat(test_picture());
  broken.data.resize(broken.data.size() / 2);
  s = d.detect(broken, &out);
  EXPECT_EQ(s.code(), StatusCode::kInvalidArgument);
  EXPECT_EQ(s.port(), "IMAGE");

  Image ok = image_from_mat(test_picture());
  EXPECT_TRUE(d.detect(ok, &out).is_ok());
}

TEST(BadImage, AnySizeWhenConfiguredSo) {
  auto cfg = config_for(data_path("tiny.onnx"), 0.6f);
  cfg.image_width = cfg.image_height = 0;
  Detector d;
  ASSERT_TRUE(open_detector(d, cfg).is_ok());
  Detections out;
  ASSERT_TRUE(d.detect_mat(test_picture(800, 800), &out).is_ok());
  EXPECT_EQ(out.image_width, 800);
  for (const auto& x : out.items) EXPECT_LE(x.box.x1, 800.0);
}

TEST(Image, RgbAndBgrInputsGiveTheSameBoxes) {
  Detector d;
  ASSERT_TRUE(open_detector(d, config_for(data_path("tiny.onnx"), 0.6f)).is_ok());
  const cv::Mat bgr = test_picture();
  cv::Mat rgb;
  cv::cvtColor(bgr, rgb, cv::COLOR_BGR2RGB);
  Image a = image_from_mat(bgr), b = image_from_mat(rgb);
  b.encoding = "rgb8";
  Detections da, db;
  ASSERT_TRUE(d.detect(a, &da).is_ok());
  ASSERT_TRUE(d.detect(b, &db).is_ok());
  expect_same_detections(da, db, 1e-6);
}

// ----------------------------------------------------------------------------- the node

using Node = yolo::YoloNode<OpenCvBackend>;

Options node_options(const std::string& model, const std::string& on_bad = "error") {
  return make_options(&Node::contract, {{"model", OptionValue::of_path(model)},
                                        {"threshold_barrier", OptionValue::of_double(0.6)},
                                        {"threshold_traffic_cone", OptionValue::of_double(0.6)},
                                        {"threshold_panel_pass_left", OptionValue::of_double(0.6)},
                                        {"threshold_panel_pass_right", OptionValue::of_double(0.6)},
                                        {"on_bad_image", OptionValue::of_string(on_bad)}});
}

TEST(Node, ContractMatchesTheBrief) {
  Contract c;
  Node::contract(c);
  ASSERT_NE(c.find_input("IMAGE"), nullptr);
  EXPECT_EQ(c.find_input("IMAGE")->policy, InputPolicy::kSample);
  ASSERT_NE(c.find_input("TRIGGER"), nullptr);
  EXPECT_EQ(c.find_input("TRIGGER")->type, "LIDAR_OBJECTS");
  EXPECT_TRUE(c.find_input("TRIGGER")->optional);
  ASSERT_NE(c.find_output("DETECTIONS"), nullptr);
  EXPECT_TRUE(c.find_option("model")->required);
  EXPECT_DOUBLE_EQ(c.find_option("threshold_barrier")->default_value.d, 0.75);
  EXPECT_DOUBLE_EQ(c.find_option("threshold_traffic_cone")->default_value.d, 0.70);
  EXPECT_DOUBLE_EQ(c.find_option("threshold_panel_pass_left")->default_value.d, 0.70);
  EXPECT_DOUBLE_EQ(c.find_option("threshold_panel_pass_right")->default_value.d, 0.70);
  EXPECT_EQ(c.find_option("input_width")->default_value.i, 640);
  EXPECT_EQ(c.find_option("input_height")->default_value.i, 352);
  for (const auto& o : c.options()) EXPECT_FALSE(o.doc.empty()) << o.name;
}

TEST(Node, EmitsOnEveryTriggerWithTheImageStamp) {
  Node node;
  FakeOpenContext octx(node_options(data_path("tiny.onnx")));
  ASSERT_TRUE(node.open(octx).is_ok());
  FakeContext ctx;
  // a trigger before any image: an empty packet, so sync joins downstream never stall
  ctx.now = 50;
  ctx.fired_port = "TRIGGER";
  ctx.inputs["TRIGGER"] = Packet::make(50, LidarObjects{});
  ASSERT_TRUE(node.process(ctx).is_ok());
  ASSERT_EQ(ctx.emitted["DETECTIONS"].size(), 1u);
  EXPECT_EQ(ctx.emitted["DETECTIONS"][0].timestamp(), 50);
  EXPECT_TRUE(ctx.emitted["DETECTIONS"][0].get<Detections>()->items.empty());

  ctx.inputs["IMAGE"] = Packet::make(70, image_from_mat(test_picture()));
  for (Timestamp t : {80, 160}) {  // two LiDAR scans sample the same frame
    ctx.now = t;
    ctx.inputs["TRIGGER"] = Packet::make(t, LidarObjects{});
    ASSERT_TRUE(node.process(ctx).is_ok());
  }
  ASSERT_EQ(ctx.emitted["DETECTIONS"].size(), 3u);
  const auto* a = ctx.emitted["DETECTIONS"][1].get<Detections>();
  const auto* b = ctx.emitted["DETECTIONS"][2].get<Detections>();
  EXPECT_EQ(ctx.emitted["DETECTIONS"][1].timestamp(), 80);
  EXPECT_EQ(ctx.emitted["DETECTIONS"][2].timestamp(), 160);
  EXPECT_EQ(a->image_stamp, 70);
  EXPECT_EQ(b->image_stamp, 70);
  EXPECT_EQ(a->image_width, 1820);
  EXPECT_FALSE(a->items.empty());
  expect_same_detections(*a, *b, 0.0);
}

TEST(Node, BadImageFailsOrIsSkipped) {
  for (const std::string mode : {"error", "skip"}) {
    Node node;
    FakeOpenContext octx(node_options(data_path("tiny.onnx"), mode));
    ASSERT_TRUE(node.open(octx).is_ok());
    FakeContext ctx;
    ctx.now = 10;
    ctx.fired_port = "IMAGE";
    ctx.inputs["IMAGE"] = Packet::make(10, image_from_mat(cv::Mat(480, 640, CV_8UC3, cv::Scalar::all(0))));
    Status s = node.process(ctx);
    if (mode == "error") {
      EXPECT_EQ(s.code(), StatusCode::kOutOfRange);
      EXPECT_EQ(s.port(), "IMAGE");
    } else {
      EXPECT_TRUE(s.is_ok());
      ASSERT_EQ(ctx.emitted["DETECTIONS"].size(), 1u);
      EXPECT_TRUE(ctx.emitted["DETECTIONS"][0].get<Detections>()->items.empty());
      ASSERT_EQ(ctx.logs.size(), 1u);
      EXPECT_NE(ctx.logs[0].find("expected 1820x940"), std::string::npos);
    }
  }
}

TEST(Node, OpenFailsClearlyOnABadModel) {
  Node node;
  FakeOpenContext octx(node_options(data_path("not_yolo.onnx")));
  Status s = node.open(octx);
  EXPECT_FALSE(s.is_ok());
  EXPECT_NE(s.message().find("not_yolo.onnx"), std::string::npos) << s.message();
}

TEST(Node, LoadsFromItsPluginAndFiresOnTheTrigger) {
  auto r = testing::NodeRunner::from_type("detector.yolo_opencv", {{"model", data_path("tiny.onnx")},
                                                                   {"threshold_barrier", "0.6"},
                                                                   {"threshold_traffic_cone", "0.6"},
                                                                   {"threshold_panel_pass_left", "0.6"},
                                                                   {"threshold_panel_pass_right", "0.6"}});
  r.push("IMAGE", from_seconds(0.05), image_from_mat(test_picture()));
  r.push("TRIGGER", from_seconds(0.08), LidarObjects{});
  r.push("IMAGE", from_seconds(0.10), image_from_mat(test_picture(1820, 940)));
  r.push("TRIGGER", from_seconds(0.16), LidarObjects{});
  ASSERT_TRUE(r.run().is_ok());
  const auto out = r.outputs_as<Detections>("DETECTIONS");
  ASSERT_EQ(out.size(), 2u);
  EXPECT_EQ(r.outputs("DETECTIONS")[0].timestamp(), from_seconds(0.08));
  EXPECT_EQ(out[0]->image_stamp, from_seconds(0.05));
  EXPECT_EQ(out[1]->image_stamp, from_seconds(0.10));
  EXPECT_FALSE(out[0]->items.empty());
}

TEST(Node, MissingModelOptionFailsValidation) {
  auto r = testing::NodeRunner::from_type("detector.yolo_opencv", {{"model", build_path("absent.onnx")}});
  r.push("TRIGGER", 1, LidarObjects{});
  const Status s = r.run();
  EXPECT_FALSE(s.is_ok());
  EXPECT_NE(s.to_string().find("absent.onnx"), std::string::npos) << s.to_string();
}

}  // namespace
}  // namespace roadwork::test
