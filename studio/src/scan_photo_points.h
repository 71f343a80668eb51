#pragma once
// The review's scan as PhotoView's picture and markers: the scan's photo, its 22 database
// landmarks (read-only, named, with lines to their iBUG counterparts), its 68 landmarks and
// 16 contour points, corrected ones with a ghost at the automatic position; a drag snaps to
// the surface cell under the pointer, an arrow key moves to the next surface cell.
#include "photo_points.h"

namespace studio {

class ReviewSession;

class ScanPhotoPoints : public PhotoPoints {
  Q_OBJECT
 public:
  explicit ScanPhotoPoints(ReviewSession* session, QObject* parent = nullptr);
  bool hasContent() const override;
  QImage photo() const override;
  std::vector<Marker> markers(bool counterparts) const override;
  PointRef selectedPoint() const override;
  void selectPoint(PointRef p) override;
  bool movePointToPixel(PointRef p, QPointF pixel) override;
  void nudge(PointRef p, QPointF at, QPointF direction) override;

 private:
  QString handToolTip(int index) const;
  ReviewSession* session_;
};

}  // namespace studio
