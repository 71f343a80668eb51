#include "video_frames.h"

#include <chrono>

#include "persona/track/follow.h"

namespace studio {

namespace {
std::unique_ptr<persona::FrameReader> open(const std::filesystem::path& video,
                                           persona::VideoInfo& info) {
  auto reader = persona::openVideo(video);
  info = reader->info();
  return reader;
}
}  // namespace

VideoFrames::VideoFrames(const std::filesystem::path& video, int ahead, int behind)
    : path_(video), ahead_(std::max(1, ahead)), behind_(std::max(0, behind)) {
  auto reader = open(video, info_);
  thread_ = std::thread([this, r = std::move(reader)]() mutable {
    reader_ = std::move(r);
    run();
  });
}

VideoFrames::VideoFrames(const std::filesystem::path& video, std::set<int> keep)
    : path_(video), ahead_(0), behind_(0), keep_(std::move(keep)) {
  auto reader = open(video, info_);
  thread_ = std::thread([this, r = std::move(reader)]() mutable {
    reader_ = std::move(r);
    run();
  });
}

VideoFrames::~VideoFrames() {
  {
    std::lock_guard<std::mutex> lock(mutex_);
    stop_ = true;
  }
  wake_.notify_all();
  if (thread_.joinable()) thread_.join();
}

void VideoFrames::request(int index) {
  if (!keep_.empty()) return;
  {
    std::lock_guard<std::mutex> lock(mutex_);
    if (want_ == index) return;
    want_ = index;
  }
  wake_.notify_all();
}

VideoFrames::Frame VideoFrames::get(int index) const {
  std::lock_guard<std::mutex> lock(mutex_);
  const auto it = frames_.find(index);
  return it == frames_.end() ? nullptr : it->second;
}

VideoFrames::Frame VideoFrames::wait(int index, int ms) {
  request(index);
  std::unique_lock<std::mutex> lock(mutex_);
  arrived_.wait_for(lock, std::chrono::milliseconds(ms),
                    [&] { return frames_.count(index) > 0 || atEnd_ || stop_ || !error_.empty(); });
  const auto it = frames_.find(index);
  return it == frames_.end() ? nullptr : it->second;
}

long VideoFrames::decoded() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return decoded_;
}

std::string VideoFrames::error() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return error_;
}

void VideoFrames::run() {
  int next = 0;  // the index the reader gives next
  for (;;) {
    bool reopen = false, keepIt = false;
    int index = 0;
    {
      std::unique_lock<std::mutex> lock(mutex_);
      // What to do next: decode frame 'next' (keeping it or skipping it), reopen, or sleep.
      auto decide = [&] {
        if (stop_) return true;
        if (!error_.empty()) return false;
        if (!keep_.empty()) {
          if (atEnd_ || next > *keep_.rbegin()) return false;
          keepIt = keep_.count(next) > 0;
          return true;
        }
        const int lo = want_ - behind_, hi = want_ + ahead_;
        for (auto it = frames_.begin(); it != frames_.end();)  // outside the window
          it = (it->first < lo || it->first > hi) ? frames_.erase(it) : std::next(it);
        if (want_ < next && !frames_.count(want_)) {
          reopen = true;  // back past the kept frames: only from the start
          return true;
        }
        if (atEnd_ || next > hi) return false;
        keepIt = next >= lo;
        return true;
      };
      wake_.wait(lock, decide);
      if (stop_) return;
      index = next;
    }
    if (reopen) {
      try {
        persona::VideoInfo info;
        reader_ = open(path_, info);
      } catch (const std::exception& e) {
        std::lock_guard<std::mutex> lock(mutex_);
        error_ = e.what();
        arrived_.notify_all();
        continue;
      }
      next = 0;
      std::lock_guard<std::mutex> lock(mutex_);
      atEnd_ = false;
      continue;
    }
    auto frame = std::make_shared<persona::RgbImage>();
    bool ok = false;
    try {
      ok = reader_->read(*frame);
    } catch (const std::exception& e) {
      std::lock_guard<std::mutex> lock(mutex_);
      error_ = e.what();
      arrived_.notify_all();
      continue;
    }
    {
      std::lock_guard<std::mutex> lock(mutex_);
      if (!ok) {
        atEnd_ = true;
      } else {
        ++next;
        ++decoded_;
        if (keepIt) frames_[index] = std::move(frame);
      }
    }
    arrived_.notify_all();
  }
}

}  // namespace studio
