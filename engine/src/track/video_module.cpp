// libpersona_video.so: video decoding and writing through OpenCV videoio (video_module.h).
// Built as a module of its own and loaded on first use, so that OpenCV videoio and what it
// links are loaded only by the commands that read or write video.
#include "track/video_module.h"

#include <opencv2/core.hpp>
#include <opencv2/core/utils/logger.hpp>
#include <opencv2/imgproc.hpp>
#include <opencv2/videoio.hpp>

#include "core/opencv_image.h"

namespace {
class Decoder : public persona::detail::VideoDecoder {
 public:
  bool open(const char* path) {
    // The backends tried in turn log each failure on stderr (GStreamer, image sequence):
    // the caller's one-line IoError says it instead.
    const auto level = cv::utils::logging::getLogLevel();
    cv::utils::logging::setLogLevel(cv::utils::logging::LOG_LEVEL_SILENT);
    const bool opened = capture_.open(path, cv::CAP_ANY) && capture_.isOpened();
    cv::utils::logging::setLogLevel(level);
    if (!opened) return false;
    fps = capture_.get(cv::CAP_PROP_FPS);
    width = static_cast<int>(capture_.get(cv::CAP_PROP_FRAME_WIDTH));
    height = static_cast<int>(capture_.get(cv::CAP_PROP_FRAME_HEIGHT));
    frameCount = static_cast<int>(capture_.get(cv::CAP_PROP_FRAME_COUNT));
    return true;
  }
  bool read(persona::RgbImage& frame, bool& not8bit) override {
    not8bit = false;
    if (!capture_.read(bgr_) || bgr_.empty()) return false;
    if (bgr_.type() != CV_8UC3) {
      not8bit = true;
      return false;
    }
    persona::detail::copyBgrToRgb(bgr_, frame);
    return true;
  }

 private:
  cv::VideoCapture capture_;
  cv::Mat bgr_;
};

class Encoder : public persona::detail::VideoEncoder {
 public:
  bool open(const char* path, int mjpg, double fps, int width, int height) {
    const int fourcc = mjpg ? cv::VideoWriter::fourcc('M', 'J', 'P', 'G')
                            : cv::VideoWriter::fourcc('m', 'p', '4', 'v');
    return writer_.open(path, fourcc, fps, cv::Size(width, height)) && writer_.isOpened();
  }
  void write(const persona::RgbImage& frame) override {
    cv::Mat rgb(frame.height, frame.width, CV_8UC3, const_cast<std::uint8_t*>(frame.rgb.data()));
    cv::cvtColor(rgb, bgr_, cv::COLOR_RGB2BGR);
    writer_.write(bgr_);
  }
  void release() override { writer_.release(); }

 private:
  cv::VideoWriter writer_;
  cv::Mat bgr_;
};
}  // namespace

extern "C" __attribute__((visibility("default"))) persona::detail::VideoDecoder*
persona_video_open_decoder(const char* path) {
  auto d = std::make_unique<Decoder>();
  return d->open(path) ? d.release() : nullptr;
}

extern "C" __attribute__((visibility("default"))) persona::detail::VideoEncoder*
persona_video_open_encoder(const char* path, int mjpg, double fps, int width, int height) {
  auto e = std::make_unique<Encoder>();
  return e->open(path, mjpg, fps, width, height) ? e.release() : nullptr;
}
