#pragma once
// Private to the engine: copying OpenCV's BGR frames into the public RgbImage.
#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>

#include "persona/core/image.h"

namespace persona::detail {

// bgr must be CV_8UC3; 'out' is resized (its buffer is reused when the size is unchanged).
inline void copyBgrToRgb(const cv::Mat& bgr, RgbImage& out) {
  out.width = bgr.cols;
  out.height = bgr.rows;
  out.rgb.resize(static_cast<std::size_t>(bgr.cols) * bgr.rows * 3);
  cv::Mat rgb(bgr.rows, bgr.cols, CV_8UC3, out.rgb.data());
  cv::cvtColor(bgr, rgb, cv::COLOR_BGR2RGB);
}

}  // namespace persona::detail
