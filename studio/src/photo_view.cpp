#include "photo_view.h"

#include <QGraphicsEllipseItem>
#include <QGraphicsPixmapItem>
#include <QImage>
#include <QKeyEvent>
#include <QMouseEvent>
#include <QPen>
#include <QRubberBand>
#include <QScrollBar>
#include <QWheelEvent>
#include <algorithm>
#include <cmath>

#include "scan_photo_points.h"

namespace studio {

namespace {
const QColor kCorrectedColour(230, 40, 220);
}  // namespace

// A marker of constant screen size (setRadius() follows the zoom); 'ref' is invalid for the
// (read-only) database landmarks, whose index is then 'hand'.
class PointItem : public QGraphicsEllipseItem {
 public:
  PointItem(PointRef ref, const QColor& colour, int hand = -1)
      : ref_(ref), colour_(colour), hand_(hand) {
    setFlag(QGraphicsItem::ItemIgnoresTransformations);
    setPen(QPen(Qt::black, 1));
    setBrush(colour);
    setZValue(ref.valid() ? 2 : 1);
  }
  PointRef ref() const { return ref_; }
  int hand() const { return hand_; }
  void setRadius(qreal r) {
    const qreal k = ref_.valid() ? 1.0 : 0.8;  // database landmarks a little smaller
    setRect(-r * k, -r * k, 2 * r * k, 2 * r * k);
  }
  void setSelectedLook(bool on) {
    setPen(on ? QPen(Qt::white, 2.5) : QPen(Qt::black, 1));
    setZValue(on ? 3 : (ref_.valid() ? 2 : 1));
  }
  void setCorrected(bool on) { setBrush(on ? kCorrectedColour : colour_); }

 private:
  PointRef ref_;
  QColor colour_;
  int hand_;
};

PhotoView::PhotoView(ReviewSession* session, QWidget* parent)
    : PhotoView(new ScanPhotoPoints(session), parent) {
  points_->setParent(this);
}

PhotoView::PhotoView(PhotoPoints* points, QWidget* parent)
    : QGraphicsView(parent), points_(points), scene_(new QGraphicsScene(this)) {
  setObjectName(QStringLiteral("photoView"));
  setScene(scene_);
  setRenderHint(QPainter::Antialiasing);
  setRenderHint(QPainter::SmoothPixmapTransform);
  setBackgroundBrush(QColor(34, 36, 43));
  setTransformationAnchor(QGraphicsView::AnchorUnderMouse);
  setDragMode(QGraphicsView::NoDrag);
  setFocusPolicy(Qt::StrongFocus);
  // Panning moves the (hidden) scroll bars; hidden, they cannot change the fitted size.
  setHorizontalScrollBarPolicy(Qt::ScrollBarAlwaysOff);
  setVerticalScrollBarPolicy(Qt::ScrollBarAlwaysOff);
  setMinimumSize(200, 200);
  band_ = new QRubberBand(QRubberBand::Rectangle, viewport());
  connect(points_, &PhotoPoints::photoChanged, this, &PhotoView::rebuildScan);
  connect(points_, &PhotoPoints::pointsChanged, this, &PhotoView::rebuildPoints);
  connect(points_, &PhotoPoints::selectedPointChanged, this, &PhotoView::updateSelection);
}

void PhotoView::rebuildScan() {
  // Keep the user's zoom across scans (centred on the same part of the photo).
  const bool keep = userZoomed_ && photo_;
  const double z = zoom();
  const QRectF old = photoRect_;
  const QPointF c = mapToScene(viewport()->rect().center());
  const QPointF rel(old.width() > 0 ? c.x() / old.width() : 0.5,
                    old.height() > 0 ? c.y() / old.height() : 0.5);
  items_.clear();
  overlays_.clear();
  scene_->clear();
  photo_ = nullptr;
  dragging_ = nullptr;
  if (!points_->hasContent()) return;
  const QImage img = points_->photo();
  if (!img.isNull()) {
    photo_ = scene_->addPixmap(QPixmap::fromImage(img));
    photo_->setZValue(0);
    photoRect_ = QRectF(0, 0, img.width(), img.height());
  } else {
    photoRect_ = QRectF(0, 0, 1000, 1000);
  }
  scene_->setSceneRect(photoRect_.adjusted(-photoRect_.width(), -photoRect_.height(),
                                           photoRect_.width(), photoRect_.height()));
  if (keep) {
    setZoom(z);
    centerOn(rel.x() * photoRect_.width(), rel.y() * photoRect_.height());
  } else {
    fitPhoto();
  }
  rebuildPoints();
}

void PhotoView::rebuildPoints() {
  for (auto* it : items_) {
    scene_->removeItem(it);
    delete it;
  }
  for (auto* it : overlays_) {
    scene_->removeItem(it);
    delete it;
  }
  items_.clear();
  overlays_.clear();
  dragging_ = nullptr;
  for (const PhotoPoints::Marker& m : points_->markers(showCounterparts_)) {
    auto* it = new PointItem(m.ref, m.colour, m.hand);
    it->setPos(m.at);
    it->setCorrected(m.corrected);
    it->setToolTip(m.toolTip);
    if (m.ghost) {
      // The ghost: a hollow ring where the automatic point is, joined to the point.
      auto* line = scene_->addLine(QLineF(*m.ghost, m.at), QPen(kCorrectedColour, 0, Qt::DashLine));
      line->setZValue(1.5);
      line->setData(0, QStringLiteral("displacement"));
      auto* ring = new PointItem({}, Qt::transparent);
      ring->setPen(QPen(m.colour, 1.5));
      ring->setBrush(Qt::NoBrush);
      ring->setPos(*m.ghost);
      ring->setZValue(1.5);
      ring->setData(0, QStringLiteral("ghost"));
      ring->setData(1, static_cast<int>(m.ref.kind));
      ring->setData(2, m.ref.index);
      ring->setToolTip(m.ghostToolTip);
      scene_->addItem(ring);
      overlays_.push_back(line);
      overlays_.push_back(ring);
    }
    if (m.counterpart) {
      auto* line = scene_->addLine(QLineF(m.at, *m.counterpart), QPen(m.colour, 0));
      line->setZValue(0.5);
      line->setData(0, QStringLiteral("counterpart"));
      overlays_.push_back(line);
    }
    scene_->addItem(it);
    items_.push_back(it);
  }
  updateMarkerSize();
  updateSelection();
}

QString PhotoView::handToolTip(int index) const {
  for (auto* it : items_)
    if (!it->ref().valid() && it->hand() == index) return it->toolTip();
  return {};
}

void PhotoView::setShowCounterparts(bool on) {
  showCounterparts_ = on;
  rebuildPoints();
}

void PhotoView::updateSelection() {
  const PointRef sel = points_->selectedPoint();
  for (auto* it : items_) it->setSelectedLook(it->ref().valid() && it->ref() == sel);
}

void PhotoView::updateMarkerSize() {
  const double fit = fitZoom();
  const double rel = fit > 0 ? zoom() / fit : 1.0;
  markerRadius_ = std::clamp(2.5 * std::sqrt(std::max(rel, 0.0)), 2.5, 8.0);
  for (auto* it : items_) it->setRadius(markerRadius_);
  for (auto* it : overlays_)
    if (it->data(0).toString() == QLatin1String("ghost"))
      static_cast<PointItem*>(it)->setRadius(markerRadius_ + 1.0);
}

std::optional<QPointF> PhotoView::pointPixel(PointRef p) const {
  for (auto* it : items_)
    if (it->ref() == p && p.valid()) return it->pos();
  return std::nullopt;
}

std::optional<QPointF> PhotoView::ghostPixel(PointRef p) const {
  for (auto* it : overlays_)
    if (it->data(0).toString() == QLatin1String("ghost") &&
        it->data(1).toInt() == static_cast<int>(p.kind) && it->data(2).toInt() == p.index)
      return it->pos();
  return std::nullopt;
}

double PhotoView::zoom() const { return transform().m11(); }

double PhotoView::fitZoom() const {
  const QRectF r = photoRect_;
  if (r.isEmpty()) return 1.0;
  const QRect v = viewport()->rect().adjusted(2, 2, -2, -2);
  return std::min(v.width() / r.width(), v.height() / r.height());
}

void PhotoView::setZoom(double z) {
  const ViewportAnchor anchor = transformationAnchor();
  setTransformationAnchor(QGraphicsView::AnchorViewCenter);
  setTransform(QTransform::fromScale(z, z));
  setTransformationAnchor(anchor);
  updateMarkerSize();
}

void PhotoView::fitPhoto() {
  userZoomed_ = false;
  if (photoRect_.isEmpty()) return;
  setZoom(fitZoom());
  centerOn(photoRect_.center());
}

void PhotoView::actualSize() {
  userZoomed_ = true;
  setZoom(1.0);
}

void PhotoView::zoomToRect(const QRectF& r) {
  if (r.width() < 1 || r.height() < 1) return;
  userZoomed_ = true;
  fitInView(r, Qt::KeepAspectRatio);
  updateMarkerSize();
}

void PhotoView::zoomToSelection() {
  const auto p = pointPixel(points_->selectedPoint());
  if (!p) return;
  userZoomed_ = true;
  if (zoom() < 4 * fitZoom()) setZoom(4 * fitZoom());
  centerOn(*p);
}

PointItem* PhotoView::itemAtView(QPoint pos) const {
  // The nearest editable marker within its radius plus 4 screen pixels.
  PointItem* best = nullptr;
  double bestD = markerRadius_ + 4.0;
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
  setFocus();
  const QPoint pos = e->position().toPoint();
  if (e->button() == Qt::LeftButton && (e->modifiers() & Qt::ShiftModifier)) {
    bandOrigin_ = pos;
    band_->setGeometry(QRect(pos, QSize()));
    band_->show();
    e->accept();
    return;
  }
  if (e->button() == Qt::LeftButton) {
    if (auto* it = itemAtView(pos)) {
      dragging_ = it;
      dragStart_ = it->pos();
      moved_ = false;
      points_->selectPoint(it->ref());
      e->accept();
      return;
    }
  }
  if (e->button() == Qt::LeftButton || e->button() == Qt::MiddleButton) {
    panning_ = true;
    panLast_ = pos;
    viewport()->setCursor(Qt::ClosedHandCursor);
    e->accept();
    return;
  }
  QGraphicsView::mousePressEvent(e);
}

void PhotoView::mouseMoveEvent(QMouseEvent* e) {
  const QPoint pos = e->position().toPoint();
  if (band_->isVisible()) {
    band_->setGeometry(QRect(bandOrigin_, pos).normalized());
    e->accept();
    return;
  }
  if (dragging_) {
    dragging_->setPos(mapToScene(pos));
    moved_ = true;
    e->accept();
    return;
  }
  if (panning_) {
    const QPoint d = pos - panLast_;
    panLast_ = pos;
    horizontalScrollBar()->setValue(horizontalScrollBar()->value() - d.x());
    verticalScrollBar()->setValue(verticalScrollBar()->value() - d.y());
    e->accept();
    return;
  }
  QGraphicsView::mouseMoveEvent(e);
}

void PhotoView::mouseReleaseEvent(QMouseEvent* e) {
  const QPoint pos = e->position().toPoint();
  if (band_->isVisible()) {
    band_->hide();
    const QRect r = QRect(bandOrigin_, pos).normalized();
    if (r.width() >= 8 && r.height() >= 8) zoomToRect(mapToScene(r).boundingRect());
    e->accept();
    return;
  }
  if (dragging_ && e->button() == Qt::LeftButton) {
    PointItem* it = dragging_;
    dragging_ = nullptr;
    const QPointF target = mapToScene(pos);
    const QPointF d = mapFromScene(target) - mapFromScene(dragStart_);
    if (moved_ && std::hypot(d.x(), d.y()) >= 1.0) {
      // On success pointsChanged rebuilds the markers at the snapped position.
      if (!points_->movePointToPixel(it->ref(), target)) it->setPos(dragStart_);
    } else {
      it->setPos(dragStart_);
    }
    e->accept();
    return;
  }
  if (panning_) {
    panning_ = false;
    viewport()->unsetCursor();
    e->accept();
    return;
  }
  QGraphicsView::mouseReleaseEvent(e);
}

void PhotoView::wheelEvent(QWheelEvent* e) {
  const double f = std::pow(1.0015, e->angleDelta().y());
  scale(f, f);
  userZoomed_ = true;
  updateMarkerSize();
  e->accept();
}

void PhotoView::resizeEvent(QResizeEvent* e) {
  QGraphicsView::resizeEvent(e);
  if (!userZoomed_)
    fitPhoto();
  else
    updateMarkerSize();
}

void PhotoView::nudge(QPointF direction) {
  const PointRef p = points_->selectedPoint();
  if (const auto at = pointPixel(p)) points_->nudge(p, *at, direction);
}

void PhotoView::keyPressEvent(QKeyEvent* e) {
  const double step = (e->modifiers() & Qt::ShiftModifier) ? 10.0 : 1.0;
  QPointF d;
  switch (e->key()) {
    case Qt::Key_Left:
      d = {-step, 0};
      break;
    case Qt::Key_Right:
      d = {step, 0};
      break;
    case Qt::Key_Up:
      d = {0, -step};
      break;
    case Qt::Key_Down:
      d = {0, step};
      break;
    default:
      QGraphicsView::keyPressEvent(e);
      return;
  }
  if (!points_->selectedPoint().valid() || (e->modifiers() & Qt::ControlModifier)) {
    QGraphicsView::keyPressEvent(e);  // scrolls; Ctrl+arrows belong to the scan list
    return;
  }
  if (step > 1.0) {
    const auto at = pointPixel(points_->selectedPoint());
    if (at) points_->movePointToPixel(points_->selectedPoint(), *at + d);
  } else {
    nudge(d);
  }
  e->accept();
}

}  // namespace studio
