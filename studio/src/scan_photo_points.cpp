#include "scan_photo_points.h"

#include "persona/core/landmark_correspondence.h"
#include "review_session.h"

namespace studio {

namespace {
const QColor kHandColour(250, 210, 40), kLandmarkColour(40, 220, 80), kContourColour(60, 120, 255);
QString handName(int i) {
  return QString::fromUtf8(std::string(persona::bosphorus::label(i)).c_str());
}
}  // namespace

ScanPhotoPoints::ScanPhotoPoints(ReviewSession* session, QObject* parent)
    : PhotoPoints(parent), session_(session) {
  connect(session_, &ReviewSession::scanChanged, this, &PhotoPoints::photoChanged);
  connect(session_, &ReviewSession::pointsChanged, this, &PhotoPoints::pointsChanged);
  connect(session_, &ReviewSession::selectedPointChanged, this, &PhotoPoints::selectedPointChanged);
}

bool ScanPhotoPoints::hasContent() const { return session_->scan() != nullptr; }

QImage ScanPhotoPoints::photo() const {
  const persona::ScanView* s = session_->scan();
  if (!s || s->image.empty()) return {};
  return QImage(s->image.rgb.data(), s->image.width, s->image.height, s->image.width * 3,
                QImage::Format_RGB888)
      .copy();
}

std::vector<PhotoPoints::Marker> ScanPhotoPoints::markers(bool counterparts) const {
  std::vector<Marker> out;
  const persona::ScanView* s = session_->scan();
  if (!s) return out;
  auto pixel = [&](const persona::Point3& p) {
    const auto px = s->pixelOf(p);
    return QPointF(px.x(), px.y());
  };
  for (int i = 0; i < static_cast<int>(s->hand2.size()); ++i) {
    const auto& p = s->hand2[static_cast<std::size_t>(i)];
    if (!p) continue;
    Marker m;
    m.hand = i;
    m.at = QPointF(p->x(), p->y());
    m.colour = kHandColour;
    m.toolTip = handToolTip(i);
    const int k = persona::bosphorus::ibugCounterpart(i);
    if (counterparts && k >= 0 && k < static_cast<int>(s->landmarks.size()) &&
        s->landmarks[static_cast<std::size_t>(k)].allFinite())
      m.counterpart = pixel(s->landmarks[static_cast<std::size_t>(k)]);
    out.push_back(std::move(m));
  }
  auto add = [&](PointKind kind, const persona::Points3& pts, const persona::Points3& autos,
                 const std::vector<bool>& corrected, const QColor& colour) {
    for (std::size_t i = 0; i < pts.size(); ++i) {
      if (!pts[i].allFinite()) continue;
      Marker m;
      m.ref = {kind, static_cast<int>(i)};
      m.at = pixel(pts[i]);
      m.colour = colour;
      m.corrected = corrected[i];
      m.toolTip =
          kind == PointKind::Landmark
              ? QStringLiteral("landmark %1 · %2")
                    .arg(i)
                    .arg(QString::fromStdString(persona::ibug::pointName(static_cast<int>(i))))
              : QStringLiteral("contour point %1").arg(i);
      if (corrected[i] && i < autos.size() && autos[i].allFinite()) {
        m.ghost = pixel(autos[i]);
        m.ghostToolTip = m.toolTip + QStringLiteral(" · automatic position");
        m.toolTip += QStringLiteral(" · corrected, %1 mm from the automatic position")
                         .arg((pts[i] - autos[i]).norm(), 0, 'f', 1);
      }
      out.push_back(std::move(m));
    }
  };
  add(PointKind::Contour, s->contour, s->automaticContour, s->contourCorrected, kContourColour);
  add(PointKind::Landmark, s->landmarks, s->automaticLandmarks, s->landmarkCorrected,
      kLandmarkColour);
  return out;
}

QString ScanPhotoPoints::handToolTip(int index) const {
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

PointRef ScanPhotoPoints::selectedPoint() const { return session_->selectedPoint(); }
void ScanPhotoPoints::selectPoint(PointRef p) { session_->selectPoint(p); }

bool ScanPhotoPoints::movePointToPixel(PointRef p, QPointF pixel) {
  return session_->movePointToPixel(p, pixel);
}

void ScanPhotoPoints::nudge(PointRef p, QPointF at, QPointF direction) {
  const persona::ScanView* s = session_->scan();
  if (!s) return;
  const auto start = s->nearestToPixel({at.x(), at.y()});
  // The first step that reaches another surface cell (cells are a few pixels apart).
  for (int k = 1; k <= 40; ++k) {
    const QPointF target = at + direction * k;
    const auto cell = s->nearestToPixel({target.x(), target.y()});
    if (cell && cell != start) {
      session_->movePointToCell(p, *cell);
      return;
    }
  }
}

}  // namespace studio
