#pragma once
// 2D view panel: a picture with editable points (PhotoPoints: the review's scan with the same
// points as the 3D view, or a track's video frame). Clicking a point selects it; dragging it
// and letting go moves it (on a scan the new position snaps to the surface cell under the
// pointer). A corrected point keeps a hollow ghost at its automatic position, joined to it.
//
// Navigation: wheel zooms at the pointer, dragging the photo (left or middle button) pans,
// Shift+drag zooms to the dragged region; fitPhoto() / actualSize(). The zoom factor stays
// when another scan opens (the first scan, and every scan until the user zooms, is fitted).
// Markers grow with the zoom (markerRadius(), screen pixels), so they do not overlap at the
// fitted size and stay easy to hit when zoomed in.
// Keys (with the photo focused): arrows nudge the selected point (a scan: to the next surface
// cell in that direction; Shift: about 10 photo pixels).
#include <QGraphicsView>
#include <optional>

#include "photo_points.h"

class QGraphicsPixmapItem;
class QRubberBand;

namespace studio {

class ReviewSession;
class PointItem;

class PhotoView : public QGraphicsView {
  Q_OBJECT
 public:
  // The review's scan (a ScanPhotoPoints of the session, owned by the view).
  explicit PhotoView(ReviewSession* session, QWidget* parent = nullptr);
  // Any picture with points (not owned).
  explicit PhotoView(PhotoPoints* points, QWidget* parent = nullptr);
  PhotoPoints* points() const { return points_; }
  // Where a point is drawn, in photo pixels (= scene coordinates); nullopt if not shown.
  std::optional<QPointF> pointPixel(PointRef p) const;
  // Where its automatic position's ghost is drawn; nullopt when the point is not corrected.
  std::optional<QPointF> ghostPixel(PointRef p) const;
  // The tooltip of read-only marker 'index' (a scan's database landmark 0..21), empty when it
  // is not shown.
  QString handToolTip(int index) const;
  // Screen pixels per photo pixel, and that of the fitted view.
  double zoom() const;
  double fitZoom() const;
  double markerRadius() const { return markerRadius_; }

 public slots:
  void fitPhoto();
  void actualSize();
  void zoomToRect(const QRectF& sceneRect);
  // Centres the selected point, zoomed in to at least 4× the fitted size.
  void zoomToSelection();
  // Draws a line from each database landmark to its iBUG counterpart.
  void setShowCounterparts(bool on);

 protected:
  void mousePressEvent(QMouseEvent* e) override;
  void mouseMoveEvent(QMouseEvent* e) override;
  void mouseReleaseEvent(QMouseEvent* e) override;
  void wheelEvent(QWheelEvent* e) override;
  void resizeEvent(QResizeEvent* e) override;
  void keyPressEvent(QKeyEvent* e) override;

 private:
  void rebuildScan();
  void rebuildPoints();
  void updateSelection();
  void updateMarkerSize();
  void setZoom(double z);
  void nudge(QPointF direction);
  PointItem* itemAtView(QPoint pos) const;

  PhotoPoints* points_;
  QGraphicsScene* scene_;
  QGraphicsPixmapItem* photo_ = nullptr;
  // The photo's rectangle; the scene extends one photo size beyond it on each side so the
  // photo can be panned at any zoom.
  QRectF photoRect_;
  std::vector<PointItem*> items_;
  std::vector<QGraphicsItem*> overlays_;  // ghosts, displacement and counterpart lines
  PointItem* dragging_ = nullptr;
  QPointF dragStart_;
  bool moved_ = false;
  bool userZoomed_ = false;
  bool showCounterparts_ = false;
  double markerRadius_ = 3.0;
  // Panning (left drag on the photo, or middle drag) and Shift+drag region zoom.
  bool panning_ = false;
  QPoint panLast_;
  QRubberBand* band_ = nullptr;
  QPoint bandOrigin_;
};

}  // namespace studio
