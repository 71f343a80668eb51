#include "photo_view.h"

#include <QGraphicsEllipseItem>
#include <QGraphicsPixmapItem>
#include <QImage>
#include <QMouseEvent>
#include <QPen>
#include <QWheelEvent>
#include <cmath>

#include "review_session.h"

namespace studio {

// A marker of constant screen size; 'ref' is invalid for the (read-only) hand landmarks.
class PointItem : public QGraphicsEllipseItem {
 public:
  PointItem(PointRef ref, const QColor& colour, qreal radius)
      : QGraphicsEllipseItem(-radius, -radius, 2 * radius, 2 * radius), ref_(ref), colour_(colour) {
    setFlag(QGraphicsItem::ItemIgnoresTransformations);
    setPen(QPen(Qt::black, 1));
    setBrush(colour);
    setZValue(ref.valid() ? 2 : 1);
  }
  PointRef ref() const { return ref_; }
  void setSelectedLook(bool on) {
    setPen(on ? QPen(Qt::white, 3) : QPen(Qt::black, 1));
    setZValue(on ? 3 : (ref_.valid() ? 2 : 1));
  }
  void setCorrected(bool on) { setBrush(on ? QColor(230, 40, 220) : colour_); }

 private:
  PointRef ref_;
  QColor colour_;
};

PhotoView::PhotoView(ReviewSession* session, QWidget* parent)
    : QGraphicsView(parent), session_(session), scene_(new QGraphicsScene(this)) {
  setObjectName(QStringLiteral("photoView"));
  setScene(scene_);
  setRenderHint(QPainter::Antialiasing);
  setRenderHint(QPainter::SmoothPixmapTransform);
  setBackgroundBrush(QColor(34, 36, 43));
  setTransformationAnchor(QGraphicsView::AnchorUnderMouse);
  setDragMode(QGraphicsView::NoDrag);
  setMinimumSize(200, 200);
  connect(session_, &ReviewSession::scanChanged, this, &PhotoView::rebuildScan);
  connect(session_, &ReviewSession::pointsChanged, this, &PhotoView::rebuildPoints);
  connect(session_, &ReviewSession::selectedPointChanged, this, &PhotoView::updateSelection);
}

void PhotoView::rebuildScan() {
  scene_->clear();
  items_.clear();
  photo_ = nullptr;
  dragging_ = nullptr;
  const persona::ScanView* s = session_->scan();
  if (!s) return;
  if (!s->image.empty()) {
    const QImage img(s->image.rgb.data(), s->image.width, s->image.height, s->image.width * 3,
                     QImage::Format_RGB888);
    photo_ = scene_->addPixmap(QPixmap::fromImage(img.copy()));
    photo_->setZValue(0);
    scene_->setSceneRect(0, 0, s->image.width, s->image.height);
  } else {
    scene_->setSceneRect(0, 0, 1000, 1000);
  }
  userZoomed_ = false;
  rebuildPoints();
  fitPhoto();
}

void PhotoView::rebuildPoints() {
  for (auto* it : items_) {
    scene_->removeItem(it);
    delete it;
  }
  items_.clear();
  dragging_ = nullptr;
  const persona::ScanView* s = session_->scan();
  if (!s) return;
  for (const auto& p : s->hand2) {
    if (!p) continue;
    auto* it = new PointItem({}, QColor(250, 210, 40), 4);
    it->setPos(p->x(), p->y());
    scene_->addItem(it);
    items_.push_back(it);
  }
  auto add = [&](PointKind kind, const persona::Points3& pts, const std::vector<bool>& corrected,
                 const QColor& colour) {
    for (std::size_t i = 0; i < pts.size(); ++i) {
      if (!pts[i].allFinite()) continue;
      auto* it = new PointItem({kind, static_cast<int>(i)}, colour, 4.5);
      const auto px = s->pixelOf(pts[i]);
      it->setPos(px.x(), px.y());
      it->setCorrected(corrected[i]);
      it->setToolTip(
          kind == PointKind::Landmark
              ? QStringLiteral("landmark %1 · %2")
                    .arg(i)
                    .arg(QString::fromStdString(persona::ibug::pointName(static_cast<int>(i))))
              : QStringLiteral("contour point %1").arg(i));
      scene_->addItem(it);
      items_.push_back(it);
    }
  };
  add(PointKind::Contour, s->contour, s->contourCorrected, QColor(60, 120, 255));
  add(PointKind::Landmark, s->landmarks, s->landmarkCorrected, QColor(40, 220, 80));
  updateSelection();
}

void PhotoView::updateSelection() {
  const PointRef sel = session_->selectedPoint();
  for (auto* it : items_) it->setSelectedLook(it->ref().valid() && it->ref() == sel);
}

std::optional<QPointF> PhotoView::pointPixel(PointRef p) const {
  for (auto* it : items_)
    if (it->ref() == p && p.valid()) return it->pos();
  return std::nullopt;
}

void PhotoView::fitPhoto() {
  if (!scene_->sceneRect().isEmpty()) fitInView(scene_->sceneRect(), Qt::KeepAspectRatio);
}

PointItem* PhotoView::itemAtView(QPoint pos) const {
  // The nearest editable marker within 8 screen pixels.
  PointItem* best = nullptr;
  double bestD = 8.0;
  for (auto* it : items_) {
    if (!it->ref().valid()) continue;
    const QPointF d = mapFromScene(it->pos()) - pos;
    const double dist = std::hypot(d.x(), d.y());
    if (dist <= bestD) {
      bestD = dist;
      best = it;
    }
  }
  return best;
}

void PhotoView::mousePressEvent(QMouseEvent* e) {
  if (e->button() == Qt::LeftButton) {
    if (auto* it = itemAtView(e->position().toPoint())) {
      dragging_ = it;
      dragStart_ = it->pos();
      moved_ = false;
      session_->selectPoint(it->ref());
      e->accept();
      return;
    }
  }
  QGraphicsView::mousePressEvent(e);
}

void PhotoView::mouseMoveEvent(QMouseEvent* e) {
  if (dragging_) {
    dragging_->setPos(mapToScene(e->position().toPoint()));
    moved_ = true;
    e->accept();
    return;
  }
  QGraphicsView::mouseMoveEvent(e);
}

void PhotoView::mouseReleaseEvent(QMouseEvent* e) {
  if (dragging_ && e->button() == Qt::LeftButton) {
    PointItem* it = dragging_;
    dragging_ = nullptr;
    const QPointF target = mapToScene(e->position().toPoint());
    const QPointF d = mapFromScene(target) - mapFromScene(dragStart_);
    if (moved_ && std::hypot(d.x(), d.y()) >= 1.0) {
      // On success pointsChanged rebuilds the markers at the snapped position.
      if (!session_->movePointToPixel(it->ref(), target)) it->setPos(dragStart_);
    } else {
      it->setPos(dragStart_);
    }
    e->accept();
    return;
  }
  QGraphicsView::mouseReleaseEvent(e);
}

void PhotoView::wheelEvent(QWheelEvent* e) {
  const double f = std::pow(1.0015, e->angleDelta().y());
  scale(f, f);
  userZoomed_ = true;
  e->accept();
}

void PhotoView::resizeEvent(QResizeEvent* e) {
  QGraphicsView::resizeEvent(e);
  if (!userZoomed_) fitPhoto();
}

}  // namespace studio
