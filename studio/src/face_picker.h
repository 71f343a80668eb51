#pragma once
// A video frame with the boxes of the faces a tracker plugin detected in it: a click on a face
// chooses whom to follow (persona::followFaceAt gives the follow start point, the same as
// `persona track --face box=x,y,w,h --face-at FRAME`: followed forward and backward from that
// frame, so any frame can be the one to click in).
#include <QImage>
#include <QWidget>
#include <optional>

#include "persona/track/track_video.h"

namespace studio {

class FacePicker : public QWidget {
  Q_OBJECT
 public:
  explicit FacePicker(QWidget* parent = nullptr);

  void setFrame(const persona::FrameFaces& frame);
  // Chooses the face at (x, y) in frame pixels; false when there is none.
  bool pickAt(double x, double y);
  // The follow start point chosen (options.choice NearestBox and its box), if any.
  const std::optional<persona::TrackOptions>& choice() const { return choice_; }
  int faceCount() const { return static_cast<int>(faces_.size()); }
  int frame() const { return frame_; }
  // Where frame pixel (x, y) is drawn in the widget.
  QPointF toWidget(double x, double y) const;

  QSize sizeHint() const override { return {640, 400}; }

 signals:
  void picked(int face);

 protected:
  void paintEvent(QPaintEvent*) override;
  void mousePressEvent(QMouseEvent* e) override;

 private:
  QRectF target() const;

  QImage image_;
  int frame_ = 0;
  std::vector<persona::DetectedFace> faces_;
  std::optional<persona::TrackOptions> choice_;
};

}  // namespace studio
