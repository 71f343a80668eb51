#pragma once
// A border around an image before a detector sees it: detectors trained on faces with context
// around them miss faces that fill the image (a tight scan photo, a close-up video frame;
// docs/method.md departure 20). One home for the border of `persona landmarks` (scan photos)
// and of the tracking loop's detections (TrackOptions::detectPad).
#include <string_view>

#include "persona/core/image.h"
#include "persona/core/landmarks.h"

namespace persona {

// What fills the border.
enum class PadFill {
  Edge,  // each border pixel repeats the nearest edge pixel of the image
  Grey,  // neutral grey (128, 128, 128)
};
std::string_view toString(PadFill f);           // "edge", "grey"
PadFill padFillFromString(std::string_view s);  // InvalidArgument for anything else

// 'image' inside a border of pad x its width (left, right) and pad x its height (top,
// bottom); 'offset' is where the image's origin lies in the result (a point p of the result
// is p - offset in the image). pad 0: the image itself.
RgbImage withBorder(const RgbImage& image, double pad, PadFill fill, Point2& offset);

}  // namespace persona
