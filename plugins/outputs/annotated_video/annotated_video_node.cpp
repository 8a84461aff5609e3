// output.annotated_video: the camera view with what the pipeline sees, as an MJPG AVI and PNGs.
#include <cstdio>
#include <filesystem>
#include <memory>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include <roadwork/opencv.h>
#include <roadwork/plugin.h>

#include "annotate.h"
#include "annotated_video_file.h"

namespace {

using roadwork::Context;
using roadwork::Contract;
using roadwork::OpenContext;
using roadwork::Status;

class AnnotatedVideoOutput : public roadwork::Node {
 public:
  static void contract(Contract& c) {
    c.input<roadwork::Roadworks>("ACTIVE").describe("roadworks being built (areas, ghosts)");
    c.input<roadwork::Detections>("DETECTIONS").describe("CNN boxes of this LiDAR frame");
    c.input<roadwork::ContourBoxes>("CONTOURS").describe("LiDAR contour boxes of this frame");
    c.input<roadwork::Image>("IMAGE").sample().optional_port()
        .describe("camera frame drawn on; unwired: a plain background of the camera's size");
    c.input<roadwork::CameraInfo>("INFO").sample().describe("camera model for projecting roadwork areas");
    c.input<roadwork::Odometry>("ODOM").sample().optional_port()
        .describe("vehicle pose and speed (else the roadworks' vehicle pose)");
    c.option_string("file", "annotated.avi").describe("MJPG AVI in the output folder; \"\" = no video");
    c.option_double("fps", 12.5).range(0.1, 240).describe("frame rate written into the video (LiDAR rate)");
    c.option_int("quality", 85).range(1, 100).describe("JPEG quality of the video frames");
    c.option_double("scale", 0.5).range(0.05, 4.0).describe("output size relative to the camera image");
    c.option_string("png_dir", "").describe("folder (in the output folder) for PNG frames; \"\" = none");
    c.option_int("png_every", 10).at_least(1).describe("write every n-th frame as PNG");
    c.option_double("near_m", 0.5).range(0.05, 10.0).describe("roadwork areas are cut this far in front of the camera (m)");
    c.option_double("fill_alpha", 0.3).range(0.0, 1.0).describe("opacity of roadwork area fills");
    c.option_bool("draw_detections", true).describe("draw CNN boxes with class and score");
    c.option_bool("draw_contours", true).describe("draw contour boxes (bottom and top lines)");
    // A display: falling behind, the newest frame wins.
    c.queue(4, roadwork::DropPolicy::kDropOldest);
  }

  Status open(OpenContext& ctx) override {
    const auto& o = ctx.options();
    scale_ = o.get_double("scale");
    png_every_ = o.get_int("png_every");
    opts_.near_m = o.get_double("near_m");
    opts_.fill_alpha = o.get_double("fill_alpha");
    opts_.detections = o.get_bool("draw_detections");
    opts_.contours = o.get_bool("draw_contours");
    image_wired_ = ctx.connected("IMAGE");
    const std::string file = o.get_string("file");
    if (!file.empty())
      video_ = std::make_unique<roadwork::outputs::AnnotatedVideoFile>(ctx.output_path(file), o.get_double("fps"),
                                                                       static_cast<int>(o.get_int("quality")));
    const std::string png = o.get_string("png_dir");
    if (!png.empty()) {
      png_dir_ = ctx.output_path(png);
      std::error_code ec;
      std::filesystem::create_directories(png_dir_, ec);
      if (ec) return Status::not_found("cannot create PNG folder " + png_dir_ + ": " + ec.message());
    }
    return Status::ok();
  }

  Status process(Context& ctx) override {
    if (!video_ && png_dir_.empty()) return Status::ok();  // no video, no PNGs: nothing to draw
    const auto* info = ctx.get<roadwork::CameraInfo>("INFO");
    const auto* image = ctx.get<roadwork::Image>("IMAGE");
    if (image_wired_ && !image) { ++skipped_; return Status::ok(); }  // no camera frame yet
    if (!image && !info) { ++skipped_; return Status::ok(); }

    if (image) {
      ROADWORK_RETURN_IF_ERROR(roadwork::check_image(*image).with_port("IMAGE"));
      const cv::Mat view = roadwork::image_view(*image);
      const int w = std::max(1, cvRound(image->width * scale_)), h = std::max(1, cvRound(image->height * scale_));
      cv::resize(view, canvas_, cv::Size(w, h), 0, 0, scale_ < 1.0 ? cv::INTER_AREA : cv::INTER_LINEAR);
      if (image->encoding == "rgb8") cv::cvtColor(canvas_, canvas_, cv::COLOR_RGB2BGR);
      if (image->encoding == "mono8") cv::cvtColor(canvas_, canvas_, cv::COLOR_GRAY2BGR);
    } else {
      canvas_.create(std::max(1, cvRound(info->height * scale_)), std::max(1, cvRound(info->width * scale_)), CV_8UC3);
      canvas_.setTo(cv::Scalar(60, 60, 60));
    }

    roadwork::outputs::FrameLayers layers;
    layers.time = ctx.timestamp();
    layers.active = ctx.get<roadwork::Roadworks>("ACTIVE");
    layers.detections = ctx.get<roadwork::Detections>("DETECTIONS");
    layers.contours = ctx.get<roadwork::ContourBoxes>("CONTOURS");
    layers.odometry = ctx.get<roadwork::Odometry>("ODOM");
    // The camera model works in the image's pixels; a frame of another size keeps its scale.
    roadwork::CameraInfo cam;
    if (info) {
      cam = *info;
      layers.camera = &cam;
    }
    roadwork::outputs::annotate(canvas_, layers, opts_);

    if (video_) ROADWORK_RETURN_IF_ERROR(video_->write(canvas_));
    if (!png_dir_.empty() && frame_ % png_every_ == 0) {
      char name[64];
      std::snprintf(name, sizeof name, "/frame_%06lld.png", static_cast<long long>(frame_));
      if (!cv::imwrite(png_dir_ + name, canvas_)) return Status::internal("cannot write " + png_dir_ + name);
    }
    ++frame_;
    return Status::ok();
  }

  Status close(Context& ctx) override {
    if (skipped_ > 0 && frame_ == 0)
      ctx.log(roadwork::LogLevel::kInfo, "no camera image arrived: " + std::to_string(skipped_) + " frames not drawn");
    else if (skipped_ > 0)
      ctx.log(roadwork::LogLevel::kInfo, std::to_string(skipped_) + " frames skipped before the first camera image");
    if (!video_) return Status::ok();
    if (video_->frames() == 0) ctx.log(roadwork::LogLevel::kWarning, "no frames: " + video_->path() + " not written");
    return video_->close();
  }

 private:
  double scale_ = 0.5;
  std::int64_t png_every_ = 10, frame_ = 0, skipped_ = 0;
  bool image_wired_ = false;
  std::string png_dir_;
  roadwork::outputs::AnnotateOptions opts_;
  std::unique_ptr<roadwork::outputs::AnnotatedVideoFile> video_;
  cv::Mat canvas_;
};

}  // namespace

ROADWORK_PLUGIN("roadwork_output_annotated_video", "1.0.0",
                roadwork::node_type<AnnotatedVideoOutput>("output.annotated_video", roadwork::kind::kOutput,
                                                          "Annotated camera video (MJPG AVI) and PNG frames"))
