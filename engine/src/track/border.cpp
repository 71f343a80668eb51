#include "persona/track/border.h"

#include <cmath>
#include <opencv2/core.hpp>
#include <string>

#include "persona/core/error.h"

namespace persona {

std::string_view toString(PadFill f) { return f == PadFill::Grey ? "grey" : "edge"; }

PadFill padFillFromString(std::string_view s) {
  if (s == "edge") return PadFill::Edge;
  if (s == "grey") return PadFill::Grey;
  throw InvalidArgument("pad fill '" + std::string(s) + "': must be edge or grey");
}

RgbImage withBorder(const RgbImage& image, double pad, PadFill fill, Point2& offset) {
  const int dx = static_cast<int>(std::lround(pad * image.width));
  const int dy = static_cast<int>(std::lround(pad * image.height));
  offset = Point2(dx, dy);
  if (dx == 0 && dy == 0) return image;
  RgbImage out;
  out.width = image.width + 2 * dx;
  out.height = image.height + 2 * dy;
  out.rgb.resize(static_cast<std::size_t>(out.width) * out.height * 3);
  const cv::Mat in(image.height, image.width, CV_8UC3, const_cast<std::uint8_t*>(image.rgb.data()));
  cv::Mat result(out.height, out.width, CV_8UC3, out.rgb.data());
  cv::copyMakeBorder(in, result, dy, dy, dx, dx,
                     fill == PadFill::Grey ? cv::BORDER_CONSTANT : cv::BORDER_REPLICATE,
                     cv::Scalar(128, 128, 128));
  return out;
}

}  // namespace persona
