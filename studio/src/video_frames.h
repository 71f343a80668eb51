#pragma once
// Video frames decoded ahead on a background thread, for playback and scrubbing: the engine's
// video module (persona::openVideo, as `persona preview` reads frames) reads in order, so the
// thread decodes from the frame wanted now up to `ahead` frames beyond it and keeps up to
// `behind` frames before it; a jump back past the kept frames reopens the video and decodes
// forward again. With a fixed set of frames (the actor's chosen source frames) it decodes the
// video once and keeps exactly those.
#include <condition_variable>
#include <filesystem>
#include <map>
#include <memory>
#include <mutex>
#include <set>
#include <string>
#include <thread>

#include "persona/core/image.h"
#include "persona/track/follow.h"
#include "persona/track/track.h"

namespace studio {

class VideoFrames {
 public:
  using Frame = std::shared_ptr<const persona::RgbImage>;
  // IoError naming the file when the video cannot be opened (before the thread starts).
  explicit VideoFrames(const std::filesystem::path& video, int ahead = 24, int behind = 8);
  VideoFrames(const std::filesystem::path& video, std::set<int> keep);
  ~VideoFrames();
  VideoFrames(const VideoFrames&) = delete;
  VideoFrames& operator=(const VideoFrames&) = delete;

  const persona::VideoInfo& info() const { return info_; }
  // The frame wanted now (window mode): decoding goes on from here.
  void request(int index);
  // The decoded frame, or nullptr when it is not (yet) decoded.
  Frame get(int index) const;
  // Waits up to 'ms' milliseconds for the frame (request()s it first in window mode).
  Frame wait(int index, int ms);
  // Frames decoded so far (for the benchmark and the tests).
  long decoded() const;
  // The last decoding error ("" when none), e.g. a file that stops decoding.
  std::string error() const;

 private:
  void run();

  std::filesystem::path path_;
  persona::VideoInfo info_;
  const int ahead_, behind_;
  const std::set<int> keep_;  // fixed-set mode when not empty
  mutable std::mutex mutex_;
  std::condition_variable wake_;     // the thread: new request or stop
  std::condition_variable arrived_;  // waiters: a frame was decoded
  std::map<int, Frame> frames_;
  int want_ = 0;
  bool stop_ = false, atEnd_ = false;
  long decoded_ = 0;
  std::string error_;
  std::unique_ptr<persona::FrameReader> reader_;  // the thread's alone
  std::thread thread_;
};

}  // namespace studio
