#include "actor_frames.h"

#include <QMetaObject>
#include <algorithm>

#include "persona/core/image.h"
#include "persona/track/follow.h"

namespace studio {

ActorFrames::ActorFrames(QObject* parent)
    : QObject(parent), stop_(std::make_shared<std::atomic<bool>>(false)) {
  pool_.setMaxThreadCount(1);
}

ActorFrames::~ActorFrames() {
  stop_->store(true);  // the worker stops at its next frame
  pool_.waitForDone();
}

void ActorFrames::clear() {
  stop_->store(true);
  stop_ = std::make_shared<std::atomic<bool>>(false);
  ++generation_;
  running_ = 0;
  thumbs_.clear();
  large_.clear();
  pending_.clear();
  video_.clear();
  videoSize_ = {};
}

void ActorFrames::request(const std::filesystem::path& video, const QSet<int>& frames) {
  if (video != video_) {
    clear();
    video_ = video;
  }
  if (video.empty()) return;
  QSet<int> wanted;
  for (int f : frames)
    if (!thumbs_.contains(f) && !pending_.contains(f)) wanted.insert(f);
  if (wanted.isEmpty()) return;
  pending_ += wanted;
  ++running_;
  const int generation = generation_;
  const auto stop = stop_;
  // Results are posted to this object's thread; the destructor waits for the worker, and
  // Qt drops events posted to an object that is gone.
  ActorFrames* self = this;
  pool_.start([self, stop, generation, video, wanted] {
    QString error;
    try {
      auto reader = persona::openVideo(video);
      const int last = *std::max_element(wanted.begin(), wanted.end());
      persona::RgbImage frame;
      for (int index = 0; index <= last && !stop->load(); ++index) {
        if (!reader->read(frame)) break;
        if (!wanted.contains(index)) continue;
        // Deep copy: the reader reuses its buffer.
        const QImage full = QImage(frame.rgb.data(), frame.width, frame.height, frame.width * 3,
                                   QImage::Format_RGB888)
                                .copy();
        const QImage big =
            std::max(full.width(), full.height()) > 720
                ? full.scaled(720, 720, Qt::KeepAspectRatio, Qt::SmoothTransformation)
                : full;
        const QImage thumb = full.scaled(160, 160, Qt::KeepAspectRatio, Qt::SmoothTransformation);
        QMetaObject::invokeMethod(
            self,
            [self, generation, index, size = full.size(), thumb, big] {
              self->arrived(generation, index, size, thumb, big);
            },
            Qt::QueuedConnection);
      }
    } catch (const std::exception& e) {
      error = QString::fromStdString(e.what());
    }
    QMetaObject::invokeMethod(
        self,
        [self, generation, error, wanted] {
          if (generation != self->generation_) return;
          self->pending_ -= wanted;
          self->running_ = std::max(0, self->running_ - 1);
          if (!error.isEmpty()) emit self->failed(error);
          if (self->running_ == 0) emit self->idle();
        },
        Qt::QueuedConnection);
  });
}

void ActorFrames::arrived(int generation, int frame, QSize full, const QImage& thumb,
                          const QImage& large) {
  if (generation != generation_) return;
  videoSize_ = full;
  thumbs_.insert(frame, thumb);
  large_.insert(frame, large);
  emit frameReady(frame);
}

}  // namespace studio
