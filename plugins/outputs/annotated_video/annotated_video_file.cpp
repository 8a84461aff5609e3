#include "annotated_video_file.h"

#include <cstdio>
#include <utility>

#include <opencv2/imgproc.hpp>

#include <roadwork/output_file.h>

namespace roadwork::outputs {

namespace {

// OpenCV's MJPEG muxer insists on an ".avi" name, so the temporary one keeps that ending:
// annotated.avi -> annotated.part.avi
std::string part_name(const std::string& path) {
  const std::string ext = ".avi";
  if (path.size() > ext.size() && path.compare(path.size() - ext.size(), ext.size(), ext) == 0)
    return path.substr(0, path.size() - ext.size()) + ".part.avi";
  return path + ".part.avi";
}

}  // namespace

AnnotatedVideoFile::AnnotatedVideoFile(std::string path, double fps, int quality)
    : path_(std::move(path)), part_path_(part_name(path_)), fps_(fps), quality_(quality) {}

AnnotatedVideoFile::~AnnotatedVideoFile() { (void)close(); }

Status AnnotatedVideoFile::write(const cv::Mat& bgr) {
  if (closed_) return Status::precondition("video " + path_ + " already closed");
  if (bgr.empty() || bgr.type() != CV_8UC3) return Status::invalid("annotated frame is not an 8-bit BGR image");
  if (!writer_.isOpened()) {
    size_ = bgr.size();
    // OpenCV's own MJPEG muxer: always built in, whatever FFmpeg/GStreamer offer.
    if (!writer_.open(part_path_, cv::CAP_OPENCV_MJPEG, cv::VideoWriter::fourcc('M', 'J', 'P', 'G'), fps_, size_))
      return Status::not_found("cannot open video writer for " + part_path_);
    writer_.set(cv::VIDEOWRITER_PROP_QUALITY, quality_);
  }
  if (bgr.size() != size_) {
    cv::resize(bgr, resized_, size_);
    writer_.write(resized_);
  } else {
    writer_.write(bgr);
  }
  ++frames_;
  return Status::ok();
}

Status AnnotatedVideoFile::close() {
  if (closed_) return Status::ok();
  closed_ = true;
  if (!writer_.isOpened()) return Status::ok();
  writer_.release();  // writes the AVI index
  return rename_durably(part_path_, path_);
}

}  // namespace roadwork::outputs
