// Source image <-> network input mapping (uniform letterbox or plain stretch) and the input blob.
#pragma once

#include <opencv2/core.hpp>
#include <string>

#include <roadwork/messages.h>

namespace roadwork::yolo {

enum class ResizeMode {
  kLetterbox,  // one scale for both axes, centred, padded with grey 114 (Ultralytics' convention)
  kStretch,    // each axis scaled on its own to fill the input (the paper's plain downscale)
};

bool parse_resize_mode(const std::string& s, ResizeMode* mode);

// Where the source image lands in the network input: input = source * scale + pad.
struct Letterbox {
  int src_width = 0, src_height = 0;
  int input_width = 0, input_height = 0;
  int resized_width = 0, resized_height = 0;  // size of the scaled image inside the input
  double scale_x = 1.0, scale_y = 1.0;        // resized / source, per axis
  int pad_x = 0, pad_y = 0;                   // offset of the scaled image in the input

  Box to_input(const Box& src) const;
  // Inverse mapping, clipped to the source image.
  Box to_source(const Box& input) const;
};

Letterbox make_letterbox(int src_width, int src_height, int input_width, int input_height, ResizeMode mode);

inline constexpr int kPadValue = 114;

// bgr/rgb 8-bit image -> float32 NCHW blob [1, 3, input_h, input_w], RGB, 0..1. `is_bgr` says
// the channel order of `image`. Same pixels as the training script (INTER_AREA, pad 114).
cv::Mat make_input_blob(const cv::Mat& image, bool is_bgr, const Letterbox& lb);

}  // namespace roadwork::yolo
