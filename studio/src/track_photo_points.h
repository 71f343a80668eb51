#pragma once
// A track's video frame as PhotoView's picture and markers: the frame (decoded by VideoFrames,
// the engine's video module), the face's 68 points as corrected (TrackCorrectionSession: the
// workspace's corrections through persona::correctTrack), corrected keyframe points in
// magenta and points moved by a neighbouring keyframe in orange, each of these with a ghost
// at the tracked position. A drag commits a correction of that point on this frame.
#include <QTimer>
#include <filesystem>
#include <memory>

#include "photo_points.h"

namespace studio {

class TrackCorrectionSession;
class VideoFrames;

class TrackPhotoPoints : public PhotoPoints {
  Q_OBJECT
 public:
  explicit TrackPhotoPoints(TrackCorrectionSession* session, QObject* parent = nullptr);
  ~TrackPhotoPoints() override;
  bool hasContent() const override;
  // The frame; without the video, or until its decoder has it, a grey picture of the video's
  // size (the GUI never waits for a decode: photoChanged() follows when the frame is there).
  QImage photo() const override;
  std::vector<Marker> markers(bool counterparts) const override;
  PointRef selectedPoint() const override { return selected_; }
  void selectPoint(PointRef p) override;
  bool movePointToPixel(PointRef p, QPointF pixel) override;

 private:
  void trackChanged();
  TrackCorrectionSession* session_;
  std::unique_ptr<VideoFrames> frames_;
  std::filesystem::path video_;
  PointRef selected_;
  mutable int pending_ = -1;  // the frame shown grey until it is decoded
  mutable QTimer poll_;       // looks for it
};

}  // namespace studio
