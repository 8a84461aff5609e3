// MJPG AVI written under a temporary name (annotated.part.avi) and renamed when closed, so `annotated.avi` is
// always a finished, indexed file.
#pragma once

#include <string>

#include <opencv2/core.hpp>
#include <opencv2/videoio.hpp>

#include <roadwork/status.h>

namespace roadwork::outputs {

class AnnotatedVideoFile {
 public:
  AnnotatedVideoFile(std::string path, double fps, int quality);
  ~AnnotatedVideoFile();  // closes (and renames) if close() was not called
  AnnotatedVideoFile(const AnnotatedVideoFile&) = delete;
  AnnotatedVideoFile& operator=(const AnnotatedVideoFile&) = delete;

  // The first frame fixes the video size; later frames of another size are resized to it.
  Status write(const cv::Mat& bgr);
  // Finishes the file; without any frame written, no file is created. Idempotent.
  Status close();

  const std::string& path() const { return path_; }
  const std::string& part_path() const { return part_path_; }
  long frames() const { return frames_; }

 private:
  std::string path_, part_path_;
  double fps_;
  int quality_;
  cv::Size size_;
  cv::VideoWriter writer_;
  cv::Mat resized_;
  long frames_ = 0;
  bool closed_ = false;
};

}  // namespace roadwork::outputs
