#pragma once
// Private to the engine: the interface of the video module libpersona_video.so (OpenCV
// videoio, which brings FFmpeg and GStreamer: about 240 shared libraries), loaded through
// core/module.h only by the commands that decode or write video.
#include "persona/core/image.h"

namespace persona::detail {

class VideoDecoder {
 public:
  virtual ~VideoDecoder() = default;
  // The next frame as RGB; false at the end. 'not8bit': the frame is not 8-bit colour.
  virtual bool read(RgbImage& frame, bool& not8bit) = 0;
  double fps = 0.0;
  int width = 0, height = 0, frameCount = 0;
};

class VideoEncoder {
 public:
  virtual ~VideoEncoder() = default;
  virtual void write(const RgbImage& frame) = 0;
  virtual void release() = 0;
};

}  // namespace persona::detail

extern "C" {
// nullptr when OpenCV cannot open the file as a video.
using PersonaVideoOpenDecoder = persona::detail::VideoDecoder* (*)(const char* path);
// mjpg != 0: MJPG (for .avi), else mp4v. nullptr when OpenCV cannot write the file.
using PersonaVideoOpenEncoder = persona::detail::VideoEncoder* (*)(const char* path, int mjpg,
                                                                   double fps, int width,
                                                                   int height);
}
