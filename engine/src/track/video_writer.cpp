#include "persona/track/video_writer.h"

#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <cctype>
#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>
#include <opencv2/videoio.hpp>
#include <string>

#include "persona/core/error.h"
#include "persona/core/files.h"

namespace persona {

struct VideoFileWriter::Impl {
  std::filesystem::path path, tmp;
  int width = 0, height = 0, frames = 0;
  cv::VideoWriter writer;
  cv::Mat bgr;
  bool finished = false;
};

VideoFileWriter::VideoFileWriter(const std::filesystem::path& path, double fps, int width,
                                 int height)
    : impl_(std::make_unique<Impl>()) {
  if (!(fps > 0) || width <= 0 || height <= 0)
    throw InvalidArgument("a video needs a positive frame rate and frame size", path);
  std::string ext = path.extension().string();
  std::transform(ext.begin(), ext.end(), ext.begin(),
                 [](unsigned char c) { return std::tolower(c); });
  if (ext != ".avi" && ext != ".mp4" && ext != ".mov" && ext != ".mkv")
    throw InvalidArgument("not a video file name (.avi, .mp4, .mov or .mkv)", path);
  if (path.has_parent_path()) ensureDirectory(path.parent_path());
  static std::atomic<unsigned> counter{0};
  impl_->path = path;
  impl_->tmp =
      path.parent_path() / ("." + path.stem().string() + ".tmp." + std::to_string(::getpid()) +
                            "." + std::to_string(counter++) + path.extension().string());
  impl_->width = width;
  impl_->height = height;
  const int fourcc = ext == ".avi" ? cv::VideoWriter::fourcc('M', 'J', 'P', 'G')
                                   : cv::VideoWriter::fourcc('m', 'p', '4', 'v');
  if (!impl_->writer.open(impl_->tmp.string(), fourcc, fps, cv::Size(width, height)) ||
      !impl_->writer.isOpened()) {
    std::error_code ec;
    std::filesystem::remove(impl_->tmp, ec);
    throw IoError("cannot write this video file (OpenCV videoio)", path);
  }
}

VideoFileWriter::~VideoFileWriter() {
  if (impl_->finished) return;
  impl_->writer.release();
  std::error_code ec;
  std::filesystem::remove(impl_->tmp, ec);
}

void VideoFileWriter::write(const RgbImage& frame) {
  if (frame.width != impl_->width || frame.height != impl_->height)
    throw InvalidArgument("frame of " + std::to_string(frame.width) + "x" +
                              std::to_string(frame.height) + " for a video of " +
                              std::to_string(impl_->width) + "x" + std::to_string(impl_->height),
                          impl_->path);
  cv::Mat rgb(frame.height, frame.width, CV_8UC3, const_cast<std::uint8_t*>(frame.rgb.data()));
  cv::cvtColor(rgb, impl_->bgr, cv::COLOR_RGB2BGR);
  impl_->writer.write(impl_->bgr);
  ++impl_->frames;
}

void VideoFileWriter::finish() {
  if (impl_->finished) return;
  impl_->writer.release();
  std::error_code ec;
  std::filesystem::rename(impl_->tmp, impl_->path, ec);
  if (ec) {
    const std::string why = ec.message();
    std::filesystem::remove(impl_->tmp, ec);
    throw IoError("cannot replace file: " + why, impl_->path);
  }
  impl_->finished = true;
}

int VideoFileWriter::frames() const { return impl_->frames; }

}  // namespace persona
