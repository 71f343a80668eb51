#pragma once
// 2D view panel: the scan's photo with the same points as the 3D view (hand landmarks,
// 68 landmarks, contour). Clicking a landmark or contour point selects it; dragging it and
// letting go moves it: the new position snaps to the surface cell under the pointer.
// Wheel zooms; the view fits the photo when a scan opens.
#include <QGraphicsView>
#include <optional>

#include "point_ref.h"

class QGraphicsPixmapItem;

namespace studio {

class ReviewSession;
class PointItem;

class PhotoView : public QGraphicsView {
  Q_OBJECT
 public:
  explicit PhotoView(ReviewSession* session, QWidget* parent = nullptr);
  // Where a point is drawn, in photo pixels (= scene coordinates); nullopt if not shown.
  std::optional<QPointF> pointPixel(PointRef p) const;
  void fitPhoto();

 protected:
  void mousePressEvent(QMouseEvent* e) override;
  void mouseMoveEvent(QMouseEvent* e) override;
  void mouseReleaseEvent(QMouseEvent* e) override;
  void wheelEvent(QWheelEvent* e) override;
  void resizeEvent(QResizeEvent* e) override;

 private:
  void rebuildScan();
  void rebuildPoints();
  void updateSelection();
  PointItem* itemAtView(QPoint pos) const;

  ReviewSession* session_;
  QGraphicsScene* scene_;
  QGraphicsPixmapItem* photo_ = nullptr;
  std::vector<PointItem*> items_;
  PointItem* dragging_ = nullptr;
  QPointF dragStart_;
  bool moved_ = false;
  bool userZoomed_ = false;
};

}  // namespace studio
