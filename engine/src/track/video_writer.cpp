#include "persona/track/video_writer.h"

#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <cctype>
#include <string>

#include "persona/core/error.h"
#include "persona/core/files.h"
#include "persona/core/module.h"
#include "track/video_module.h"

namespace persona {

struct VideoFileWriter::Impl {
  std::filesystem::path path, tmp;
  int width = 0, height = 0, frames = 0;
  std::unique_ptr<detail::VideoEncoder> writer;  // OpenCV videoio, in the video module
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
  static const auto open =
      detail::moduleFunction<PersonaVideoOpenEncoder>("video", "persona_video_open_encoder");
  impl_->writer.reset(open(impl_->tmp.c_str(), ext == ".avi" ? 1 : 0, fps, width, height));
  if (!impl_->writer) {
    std::error_code ec;
    std::filesystem::remove(impl_->tmp, ec);
    throw IoError("cannot write this video file (OpenCV videoio)", path);
  }
}

VideoFileWriter::~VideoFileWriter() {
  if (impl_->finished) return;
  if (impl_->writer) impl_->writer->release();
  std::error_code ec;
  std::filesystem::remove(impl_->tmp, ec);
}

void VideoFileWriter::write(const RgbImage& frame) {
  if (frame.width != impl_->width || frame.height != impl_->height)
    throw InvalidArgument("frame of " + std::to_string(frame.width) + "x" +
                              std::to_string(frame.height) + " for a video of " +
                              std::to_string(impl_->width) + "x" + std::to_string(impl_->height),
                          impl_->path);
  impl_->writer->write(frame);
  ++impl_->frames;
}

void VideoFileWriter::finish() {
  if (impl_->finished) return;
  impl_->writer->release();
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
