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

#include "persona/core/landmark_correspondence.h"
#include "review_session.h"

namespace studio {

namespace {
const QColor kHandColour(250, 210, 40), kLandmarkColour(40, 220, 80), kContourColour(60, 120, 255),
    kCorrectedColour(230, 40, 220);
QString handName(int i) {
  return QString::fromUtf8(std::string(persona::bosphorus::label(i)).c_str());
}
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
    : QGraphicsView(parent), session_(session), scene_(new QGraphicsScene(this)) {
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
  connect(session_, &ReviewSession::scanChanged, this, &PhotoView::rebuildScan);
  connect(session_, &ReviewSession::pointsChanged, this, &PhotoView::rebuildPoints);
  connect(session_, &ReviewSession::selectedPointChanged, this, &PhotoView::updateSelection);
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
  const persona::ScanView* s = session_->scan();
  if (!s) return;
  if (!s->image.empty()) {
    const QImage img(s->image.rgb.data(), s->image.width, s->image.height, s->image.width * 3,
                     QImage::Format_RGB888);
    photo_ = scene_->addPixmap(QPixmap::fromImage(img.copy()));
    photo_->setZValue(0);
    photoRect_ = QRectF(0, 0, s->image.width, s->image.height);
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
  const persona::ScanView* s = session_->scan();
  if (!s) return;
  auto pixel = [&](const persona::Point3& p) {
    const auto px = s->pixelOf(p);
    return QPointF(px.x(), px.y());
  };
  for (int i = 0; i < static_cast<int>(s->hand2.size()); ++i) {
    const auto& p = s->hand2[static_cast<std::size_t>(i)];
    if (!p) continue;
    auto* it = new PointItem({}, kHandColour, i);
    it->setPos(p->x(), p->y());
    scene_->addItem(it);
    items_.push_back(it);
  }
  auto add = [&](PointKind kind, const persona::Points3& pts, const persona::Points3& autos,
                 const std::vector<bool>& corrected, const QColor& colour) {
    for (std::size_t i = 0; i < pts.size(); ++i) {
      if (!pts[i].allFinite()) continue;
      auto* it = new PointItem({kind, static_cast<int>(i)}, colour);
      const QPointF at = pixel(pts[i]);
      it->setPos(at);
      it->setCorrected(corrected[i]);
      QString tip =
          kind == PointKind::Landmark
              ? QStringLiteral("landmark %1 · %2")
                    .arg(i)
                    .arg(QString::fromStdString(persona::ibug::pointName(static_cast<int>(i))))
              : QStringLiteral("contour point %1").arg(i);
      if (corrected[i] && i < autos.size() && autos[i].allFinite()) {
        // The ghost: a hollow ring where preprocessing put the point, joined to it.
        const QPointF ghost = pixel(autos[i]);
        auto* line = scene_->addLine(QLineF(ghost, at), QPen(kCorrectedColour, 0, Qt::DashLine));
        line->setZValue(1.5);
        line->setData(0, QStringLiteral("displacement"));
        auto* ring = new PointItem({}, Qt::transparent);
        ring->setPen(QPen(colour, 1.5));
        ring->setBrush(Qt::NoBrush);
        ring->setPos(ghost);
        ring->setZValue(1.5);
        ring->setData(0, QStringLiteral("ghost"));
        ring->setData(1, static_cast<int>(kind));
        ring->setData(2, static_cast<int>(i));
        ring->setToolTip(tip + QStringLiteral(" · automatic position"));
        scene_->addItem(ring);
        overlays_.push_back(line);
        overlays_.push_back(ring);
        tip += QStringLiteral(" · corrected, %1 mm from the automatic position")
                   .arg((pts[i] - autos[i]).norm(), 0, 'f', 1);
      }
      it->setToolTip(tip);
      scene_->addItem(it);
      items_.push_back(it);
    }
  };
  add(PointKind::Contour, s->contour, s->automaticContour, s->contourCorrected, kContourColour);
  add(PointKind::Landmark, s->landmarks, s->automaticLandmarks, s->landmarkCorrected,
      kLandmarkColour);
  // Database landmarks: named, with their iBUG counterpart and how far it is.
  for (auto* it : items_) {
    if (it->hand() < 0) continue;
    it->setToolTip(handToolTip(it->hand()));
    const int k = persona::bosphorus::ibugCounterpart(it->hand());
    if (!showCounterparts_ || k < 0 || k >= static_cast<int>(s->landmarks.size()) ||
        !s->landmarks[static_cast<std::size_t>(k)].allFinite())
      continue;
    auto* line = scene_->addLine(
        QLineF(it->pos(), pixel(s->landmarks[static_cast<std::size_t>(k)])), QPen(kHandColour, 0));
    line->setZValue(0.5);
    line->setData(0, QStringLiteral("counterpart"));
    overlays_.push_back(line);
  }
  updateMarkerSize();
  updateSelection();
}

QString PhotoView::handToolTip(int index) const {
  const persona::ScanView* s = session_->scan();
  if (!s || index < 0 || index >= static_cast<int>(s->hand2.size()) ||
      !s->hand2[static_cast<std::size_t>(index)])
    return {};
  QString tip = tr("database landmark %1 · %2 (from the .lm2/.lm3 file, read-only)")
                    .arg(index)
                    .arg(handName(index));
  const int k = persona::bosphorus::ibugCounterpart(index);
  if (k < 0) return tip + tr(" · no iBUG counterpart");
  tip += tr(" · iBUG %1 (%2)").arg(k).arg(QString::fromStdString(persona::ibug::pointName(k)));
  if (k < static_cast<int>(s->landmarks.size()) &&
      s->landmarks[static_cast<std::size_t>(k)].allFinite()) {
    const auto px = s->pixelOf(s->landmarks[static_cast<std::size_t>(k)]);
    const auto& h = *s->hand2[static_cast<std::size_t>(index)];
    tip += tr(" is %1 px away").arg((px - h).norm(), 0, 'f', 1);
    if (const auto& h3 = s->hand3[static_cast<std::size_t>(index)])
      tip += tr(", %1 mm").arg((*h3 - s->landmarks[static_cast<std::size_t>(k)]).norm(), 0, 'f', 1);
  }
  return tip;
}

void PhotoView::setShowCounterparts(bool on) {
  showCounterparts_ = on;
  rebuildPoints();
}

void PhotoView::updateSelection() {
  const PointRef sel = session_->selectedPoint();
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
  const auto p = pointPixel(session_->selectedPoint());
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
      session_->selectPoint(it->ref());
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
      if (!session_->movePointToPixel(it->ref(), target)) it->setPos(dragStart_);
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
  const PointRef p = session_->selectedPoint();
  const persona::ScanView* s = session_->scan();
  const auto at = pointPixel(p);
  if (!s || !at) return;
  const auto start = s->nearestToPixel({at->x(), at->y()});
  // The first step that reaches another surface cell (cells are a few pixels apart).
  for (int k = 1; k <= 40; ++k) {
    const QPointF target = *at + direction * k;
    const auto cell = s->nearestToPixel({target.x(), target.y()});
    if (cell && cell != start) {
      session_->movePointToCell(p, *cell);
      return;
    }
  }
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
  if (!session_->selectedPoint().valid() || (e->modifiers() & Qt::ControlModifier)) {
    QGraphicsView::keyPressEvent(e);  // scrolls; Ctrl+arrows belong to the scan list
    return;
  }
  if (step > 1.0) {
    const auto at = pointPixel(session_->selectedPoint());
    if (at) session_->movePointToPixel(session_->selectedPoint(), *at + d);
  } else {
    nudge(d);
  }
  e->accept();
}

}  // namespace studio
