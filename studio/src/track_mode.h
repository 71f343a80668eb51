#pragma once
// The "Track" mode: landmark correction on a track's video frames (README "Track
// corrections in the studio"). The frame large in the review's PhotoView (TrackPhotoPoints):
// drag a point to correct it on this frame; the correction is carried to the neighbouring
// frames by the engine (persona::correctTrack: linear between keyframes, fading out over the
// falloff), each carried point drawn with a ghost at its tracked position. Under it a timeline
// of the face's frames (untracked ones black, corrected keyframes as magenta ticks; click or
// drag to go to a frame) and frame stepping. The dock: which track and face, undo / redo of
// this track's corrections (across restarts), putting a point back, and the track's edits.
#include <QObject>
#include <QWidget>

class QComboBox;
class QDockWidget;
class QLabel;
class QListWidget;
class QPushButton;
class QSpinBox;

namespace studio {

class MainWindow;
class PhotoView;
class TrackCorrectionSession;
class TrackPhotoPoints;

// One row of the face's frames with its corrected keyframes.
class TrackTimeline : public QWidget {
  Q_OBJECT
 public:
  explicit TrackTimeline(TrackCorrectionSession* session, QWidget* parent = nullptr);
  QSize sizeHint() const override { return {600, 28}; }
  QSize minimumSizeHint() const override { return {120, 28}; }
  int frameAt(int x) const;
  int xOf(int frame) const;

 protected:
  void paintEvent(QPaintEvent*) override;
  void mousePressEvent(QMouseEvent* e) override;
  void mouseMoveEvent(QMouseEvent* e) override;

 private:
  TrackCorrectionSession* session_;
};

class TrackMode : public QObject {
  Q_OBJECT
 public:
  // Builds the page and its dock and adds them to the window's modes ("trackMode").
  explicit TrackMode(MainWindow* window);
  TrackCorrectionSession* session() const { return session_; }
  PhotoView* photoView() const { return photo_; }
  TrackTimeline* timeline() const { return timeline_; }
  QWidget* page() const { return page_; }

 private:
  void workspaceChanged();
  // The mode shown: its track list brought up to date, the first track opened when none is.
  void shown();
  void trackChanged();
  void update();

  MainWindow* window_;
  TrackCorrectionSession* session_;
  TrackPhotoPoints* points_;
  QWidget* page_;
  PhotoView* photo_;
  TrackTimeline* timeline_;
  QSpinBox* frame_;
  QLabel* status_;
  QComboBox* trackBox_;
  QComboBox* faceBox_;
  QPushButton *undo_, *redo_, *remove_;
  QListWidget* history_;
  QDockWidget* dock_;
  bool rebuilding_ = false;
};

}  // namespace studio
