#pragma once
// The actor's video frames a Persona's masks came from, decoded in the background through the
// engine's video module (persona::openVideo, as `persona preview` reads the actor's frames)
// on a thread pool of its own (one worker): one pass over the video per request, keeping each
// requested frame as a thumbnail (at most 160 px) and a large image (at most 720 px). The GUI
// thread never decodes; frameReady() says when a frame has arrived.
#include <QHash>
#include <QImage>
#include <QObject>
#include <QSet>
#include <QThreadPool>
#include <atomic>
#include <filesystem>
#include <memory>

namespace studio {

class ActorFrames : public QObject {
  Q_OBJECT
 public:
  explicit ActorFrames(QObject* parent = nullptr);
  ~ActorFrames() override;

  // Decodes the frames of 'video' not yet cached (another video empties the cache).
  void request(const std::filesystem::path& video, const QSet<int>& frames);
  void clear();
  QImage thumbnail(int frame) const { return thumbs_.value(frame); }
  QImage large(int frame) const { return large_.value(frame); }
  bool busy() const { return running_ > 0; }
  int cachedCount() const { return static_cast<int>(thumbs_.size()); }
  // The video's frame size (of the frames decoded so far), for drawing in video pixels.
  QSize videoSize() const { return videoSize_; }

 signals:
  void frameReady(int frame);
  void failed(const QString& message);
  void idle();  // every requested frame is decoded (or failed)

 private:
  void arrived(int generation, int frame, QSize full, const QImage& thumb, const QImage& large);

  std::filesystem::path video_;
  QHash<int, QImage> thumbs_, large_;
  QSet<int> pending_;
  QSize videoSize_;
  int generation_ = 0;
  int running_ = 0;
  std::shared_ptr<std::atomic<bool>> stop_;
  QThreadPool pool_;  // last member: destroyed (and waited for) first
};

}  // namespace studio
