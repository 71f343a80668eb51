#include "track_photo_points.h"

#include <algorithm>

#include "persona/core/landmarks.h"
#include "track_correction_session.h"
#include "video_frames.h"

namespace studio {

namespace {
const QColor kLandmarkColour(40, 220, 80), kCarriedColour(255, 150, 40);
// Frames kept around the shown one, so that stepping back and forth near a keyframe (and an
// undo's jump to it) finds them decoded.
constexpr int kAhead = 24, kBehind = 24;
constexpr int kPollMs = 20;
}  // namespace

TrackPhotoPoints::TrackPhotoPoints(TrackCorrectionSession* session, QObject* parent)
    : PhotoPoints(parent), session_(session) {
  connect(session_, &TrackCorrectionSession::trackChanged, this, &TrackPhotoPoints::trackChanged);
  connect(session_, &TrackCorrectionSession::frameChanged, this, &PhotoPoints::photoChanged);
  connect(session_, &TrackCorrectionSession::correctionsChanged, this, &PhotoPoints::pointsChanged);
  poll_.setInterval(kPollMs);
  connect(&poll_, &QTimer::timeout, this, [this] {
    if (!frames_ || pending_ < 0 || pending_ != session_->frame()) {
      poll_.stop();
      return;
    }
    if (frames_->get(pending_)) {
      poll_.stop();
      emit photoChanged();
    } else if (const std::string e = frames_->error(); !e.empty()) {
      poll_.stop();  // it will not come: the frame stays grey
      emit session_->message(TrackCorrectionSession::Warning,
                             tr("track video: %1").arg(QString::fromStdString(e)));
    }
  });
}

TrackPhotoPoints::~TrackPhotoPoints() = default;

void TrackPhotoPoints::trackChanged() {
  if (session_->video() != video_) {
    frames_.reset();
    video_ = session_->video();
    if (!video_.empty()) {
      try {
        frames_ = std::make_unique<VideoFrames>(video_, kAhead, kBehind);
      } catch (const std::exception& e) {
        emit session_->message(TrackCorrectionSession::Warning,
                               tr("track video: %1").arg(QString::fromStdString(e.what())));
      }
    }
  }
  selectPoint({});
  emit photoChanged();
}

bool TrackPhotoPoints::hasContent() const { return session_->tracked() != nullptr; }

QImage TrackPhotoPoints::photo() const {
  const persona::Track* t = session_->tracked();
  if (!t) return {};
  if (frames_) {
    const int frame = session_->frame();
    frames_->request(frame);
    if (auto f = frames_->get(frame)) {
      pending_ = -1;
      return QImage(f->rgb.data(), f->width, f->height, f->width * 3, QImage::Format_RGB888).copy();
    }
    pending_ = frame;
    if (!poll_.isActive()) poll_.start();
  }
  QImage grey(std::max(t->video.width, 1), std::max(t->video.height, 1), QImage::Format_RGB888);
  grey.fill(QColor(70, 72, 80));
  return grey;
}

std::vector<PhotoPoints::Marker> TrackPhotoPoints::markers(bool) const {
  std::vector<Marker> out;
  const persona::Points2* shown = session_->correctedPoints();
  const persona::Points2* tracked = session_->trackedPoints();
  if (!shown || !tracked) return out;
  for (int i = 0; i < static_cast<int>(shown->size()); ++i) {
    const auto& p = (*shown)[static_cast<std::size_t>(i)];
    const auto& t = (*tracked)[static_cast<std::size_t>(i)];
    Marker m;
    m.ref = {PointKind::Landmark, i};
    m.at = QPointF(p.x(), p.y());
    m.corrected = session_->isKeyframe(i);
    const bool moved = (p - t).norm() > 1e-9;
    m.colour = moved && !m.corrected ? kCarriedColour : kLandmarkColour;
    m.toolTip = QStringLiteral("landmark %1 · %2")
                    .arg(i)
                    .arg(QString::fromStdString(persona::ibug::pointName(i)));
    if (moved) {
      m.ghost = QPointF(t.x(), t.y());
      m.ghostToolTip = m.toolTip + tr(" · tracked position");
      m.toolTip += (m.corrected ? tr(" · corrected on this frame, %1 px from the tracked position")
                                : tr(" · moved %1 px by a correction on a nearby frame"))
                       .arg((p - t).norm(), 0, 'f', 1);
    }
    out.push_back(std::move(m));
  }
  return out;
}

void TrackPhotoPoints::selectPoint(PointRef p) {
  if (p == selected_) return;
  selected_ = p;
  emit selectedPointChanged(p);
}

bool TrackPhotoPoints::movePointToPixel(PointRef p, QPointF pixel) {
  if (!p.valid() || p.kind != PointKind::Landmark) return false;
  return session_->correct(p.index, pixel.x(), pixel.y());
}

}  // namespace studio
