#pragma once
// Frames into a video file through OpenCV videoio, saved atomically like every other file:
// the frames go to a temporary file beside the target (same extension, so that OpenCV picks
// the same container), renamed over the target by finish().
#include <filesystem>
#include <memory>

#include "persona/core/image.h"

namespace persona {

class VideoFileWriter {
 public:
  // .avi: MJPG; .mp4, .mov, .mkv: mp4v (both written and read back by Debian's OpenCV).
  // IoError naming the file when OpenCV cannot write it; InvalidArgument for a size or
  // frame rate that is not positive.
  VideoFileWriter(const std::filesystem::path& path, double fps, int width, int height);
  // Without finish() (an error on the way), the temporary file is removed.
  ~VideoFileWriter();
  VideoFileWriter(const VideoFileWriter&) = delete;
  VideoFileWriter& operator=(const VideoFileWriter&) = delete;

  // One RGB frame of the size given at construction (InvalidArgument otherwise).
  void write(const RgbImage& frame);
  // Closes the file and renames it to its real name.
  void finish();
  int frames() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace persona
