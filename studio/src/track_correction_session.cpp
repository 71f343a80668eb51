#include "track_correction_session.h"

#include <algorithm>
#include <set>

#include "file_lookup.h"
#include "guarded.h"
#include "persona/core/error.h"
#include "persona/workspace/workspace.h"
#include "user_name.h"

namespace studio {

namespace {
std::string s(const QString& q) { return q.toStdString(); }
}  // namespace

TrackCorrectionSession::TrackCorrectionSession(QObject* parent) : QObject(parent) {}
TrackCorrectionSession::~TrackCorrectionSession() = default;

template <typename F>
bool TrackCorrectionSession::guarded(const QString& what, F&& f) {
  return runGuarded(what, f, [this](const QString& m) { emit message(Error, m); });
}

bool TrackCorrectionSession::setWorkspace(const QString& file) {
  ws_.reset();
  file_.clear();
  tracked_.reset();
  corrected_.reset();
  corrections_ = {};
  face_ = -1;
  frame_ = 0;
  const bool ok = file.isEmpty() || guarded(tr("Track corrections"), [&] {
                    ws_ = std::make_unique<persona::Workspace>(
                        persona::Workspace::open(s(file), s(userName())));
                  });
  emit trackChanged();
  return ok;
}

QStringList TrackCorrectionSession::trackFiles() const {
  QStringList out;
  if (!ws_) return out;
  for (const auto& p : ws_->sources(persona::SourceKind::Track))
    out << QString::fromStdString(p.string());
  return out;
}

bool TrackCorrectionSession::openTrack(const QString& file) {
  tracked_.reset();
  corrected_.reset();
  corrections_ = {};
  stale_.clear();
  file_.clear();
  video_.clear();
  face_ = -1;
  frame_ = 0;
  bool ok = true;
  if (ws_ && !file.isEmpty()) {
    ok = guarded(tr("Track %1").arg(file), [&] {
      const std::filesystem::path path = std::filesystem::absolute(s(file)).lexically_normal();
      tracked_ = persona::readTrack(path);
      ws_->addSource(persona::SourceKind::Track, path);
      file_ = QString::fromStdString(path.string());
      video_ = resolveBeside(tracked_->video.path, path.parent_path());
      if (!tracked_->faces.empty()) face_ = tracked_->faces.front().id;
    });
    if (ok) ok = reload();
    if (!ok) tracked_.reset();
  }
  if (const persona::FaceTrack* f = tracked_ ? tracked_->findFace(face_) : nullptr)
    for (const auto& fr : f->frames)
      if (fr.success) {
        frame_ = fr.index;
        break;
      }
  emit trackChanged();
  emit frameChanged();
  return ok;
}

bool TrackCorrectionSession::reload() {
  if (!ws_ || !tracked_) return false;
  return guarded(tr("Track %1").arg(file_), [&] {
    std::vector<std::string> stale;
    corrections_ = ws_->currentTrackCorrections(s(file_), *tracked_, &stale);
    corrected_ = persona::correctTrack(*tracked_, corrections_);
    if (stale != stale_)  // said once, not again on every edit
      for (const auto& why : stale)
        emit message(Warning,
                     tr("%1: correction left out, %2").arg(file_, QString::fromStdString(why)));
    stale_ = std::move(stale);
  });
}

std::vector<int> TrackCorrectionSession::faceIds() const {
  std::vector<int> out;
  if (tracked_)
    for (const auto& f : tracked_->faces) out.push_back(f.id);
  return out;
}

void TrackCorrectionSession::setFace(int id) {
  if (id == face_) return;
  face_ = id;
  emit trackChanged();
  emit frameChanged();
}

void TrackCorrectionSession::setFrame(int index) {
  index = std::clamp(index, 0, std::max(0, frameCount() - 1));
  if (index == frame_) return;
  frame_ = index;
  emit frameChanged();
}

int TrackCorrectionSession::frameCount() const {
  if (!tracked_) return 0;
  int last = -1;
  for (const auto& f : tracked_->faces)
    if (!f.frames.empty()) last = std::max(last, f.frames.back().index);
  return std::max(tracked_->video.frameCount, last + 1);
}

namespace {
const persona::Points2* pointsOf(const std::optional<persona::Track>& t, int face, int frame) {
  const persona::FaceTrack* f = t ? t->findFace(face) : nullptr;
  const persona::TrackFrame* fr = f ? f->find(frame) : nullptr;
  return fr && fr->success ? &fr->points : nullptr;
}
}  // namespace

const persona::Points2* TrackCorrectionSession::trackedPoints() const {
  return pointsOf(tracked_, face_, frame_);
}
const persona::Points2* TrackCorrectionSession::correctedPoints() const {
  return pointsOf(corrected_, face_, frame_);
}

bool TrackCorrectionSession::isKeyframe(int point) const {
  return std::any_of(corrections_.points.begin(), corrections_.points.end(), [&](const auto& c) {
    return c.face == face_ && c.frame == frame_ && c.point == point;
  });
}

std::vector<int> TrackCorrectionSession::keyframes() const {
  std::set<int> frames;
  for (const auto& c : corrections_.points)
    if (c.face == face_) frames.insert(c.frame);
  return {frames.begin(), frames.end()};
}

bool TrackCorrectionSession::correct(int point, double x, double y) {
  const persona::Points2* tracked = trackedPoints();
  const persona::Points2* shown = correctedPoints();
  if (!ws_ || !tracked || !shown || point < 0 || point >= persona::ibug::kCount) {
    emit message(Warning, tr("face %1 is not tracked on frame %2").arg(face_).arg(frame_));
    return false;
  }
  const auto i = static_cast<std::size_t>(point);
  const bool ok = guarded(tr("Track %1").arg(file_), [&] {
    ws_->correctTrackPoint(s(file_), face_, frame_, point, {x, y}, (*shown)[i], (*tracked)[i]);
  });
  reload();
  emit correctionsChanged();
  return ok;
}

bool TrackCorrectionSession::removeCorrection(int point) {
  const persona::Points2* tracked = trackedPoints();
  const persona::Points2* shown = correctedPoints();
  if (!ws_ || !tracked || !shown || !isKeyframe(point)) return false;
  const auto i = static_cast<std::size_t>(point);
  const bool ok = guarded(tr("Track %1").arg(file_), [&] {
    ws_->removeTrackCorrection(s(file_), face_, frame_, point, (*shown)[i], (*tracked)[i]);
  });
  reload();
  emit correctionsChanged();
  return ok;
}

bool TrackCorrectionSession::canUndo() const {
  return ws_ && !file_.isEmpty() && !ws_->trackCorrectionUndoStack(s(file_)).empty();
}
bool TrackCorrectionSession::canRedo() const {
  return ws_ && !file_.isEmpty() && !ws_->trackCorrectionRedoStack(s(file_)).empty();
}

bool TrackCorrectionSession::undo() {
  if (!canUndo()) return false;
  std::optional<persona::TrackCorrectionRecord> r;
  guarded(tr("Undo"), [&] { r = ws_->undoTrackCorrection(s(file_)); });
  reload();
  if (r && r->correction.face == face_) setFrame(r->correction.frame);
  emit correctionsChanged();
  return r.has_value();
}

bool TrackCorrectionSession::redo() {
  if (!canRedo()) return false;
  std::optional<persona::TrackCorrectionRecord> r;
  guarded(tr("Redo"), [&] { r = ws_->redoTrackCorrection(s(file_)); });
  reload();
  if (r && r->correction.face == face_) setFrame(r->correction.frame);
  emit correctionsChanged();
  return r.has_value();
}

std::vector<persona::TrackCorrectionRecord> TrackCorrectionSession::history() const {
  if (!ws_ || file_.isEmpty()) return {};
  return ws_->trackCorrectionEdits(s(file_));
}

}  // namespace studio
