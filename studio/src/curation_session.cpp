#include "curation_session.h"

#include "file_lookup.h"
#include "guarded.h"
#include "persona/core/error.h"
#include "persona/geometry/procrustes.h"
#include "persona/track/track.h"
#include "persona/workspace/workspace.h"
#include "user_name.h"

namespace studio {

namespace {
std::string s(const QString& q) { return q.toStdString(); }

}  // namespace

CurationSession::CurationSession(QObject* parent) : QObject(parent) {}
CurationSession::~CurationSession() = default;

template <typename F>
bool CurationSession::guarded(const QString& what, F&& f) {
  return runGuarded(what, f, [this](const QString& m) { emit message(Error, m); });
}

bool CurationSession::setWorkspace(const QString& file) {
  ws_.reset();
  file_.clear();
  persona_.reset();
  if (file.isEmpty()) {
    emit personaChanged();
    return true;
  }
  const bool ok = guarded(tr("Persona curation"), [&] {
    ws_ = std::make_unique<persona::Workspace>(persona::Workspace::open(s(file), s(userName())));
  });
  emit personaChanged();
  return ok;
}

QStringList CurationSession::personaFiles() const {
  QStringList out;
  if (!ws_) return out;
  for (const auto& p : ws_->sources(persona::SourceKind::Persona))
    out << QString::fromStdString(p.string());
  return out;
}

bool CurationSession::reload() {
  const bool ok =
      guarded(tr("Persona %1").arg(file_), [&] { persona_ = ws_->curatedPersona(s(file_)); });
  if (!ok) persona_.reset();
  emit personaChanged();
  return ok;
}

bool CurationSession::openPersona(const QString& file) {
  file_.clear();
  persona_.reset();
  fileIdentity_.clear();
  video_.clear();
  track_.clear();
  trackPoints_.clear();
  if (file.isEmpty() || !ws_) {
    emit personaChanged();
    return !ws_ ? file.isEmpty() : true;
  }
  const bool ok = guarded(tr("Persona %1").arg(file), [&] {
    const persona::Persona onDisk = persona::readPersona(s(file));
    fileIdentity_ = persona::personaIdentity(onDisk);
    ws_->addSource(persona::SourceKind::Persona, s(file));
  });
  if (!ok) {
    emit personaChanged();
    return false;
  }
  file_ = QString::fromStdString(std::filesystem::absolute(s(file)).lexically_normal().string());
  // The Persona, then its video and track, then one personaChanged() (views need all three).
  if (!guarded(tr("Persona %1").arg(file_), [&] { persona_ = ws_->curatedPersona(s(file_)); })) {
    persona_.reset();
    emit personaChanged();
    return false;
  }
  const std::filesystem::path folder = std::filesystem::path(s(file_)).parent_path();
  video_ = resolveBeside(persona_->trackVideo, folder);
  track_ = resolveBeside(persona_->trackPath, folder);
  trackPoints_.clear();
  if (!track_.empty())
    guarded(tr("Actor track %1").arg(QString::fromStdString(track_.string())), [&] {
      const persona::Track t = persona::readTrack(track_);
      for (const auto& f : t.faces)
        if (f.id == persona_->face)
          for (const auto& fr : f.frames)
            if (fr.success) trackPoints_[fr.index] = fr.points;
    });
  if (video_.empty() && !persona_->trackVideo.empty())
    emit message(Warning, tr("the actor's video %1 was not found: no source frames")
                              .arg(QString::fromStdString(persona_->trackVideo)));
  emit personaChanged();
  return true;
}

std::vector<CurationClassRow> CurationSession::classRows() const {
  std::vector<CurationClassRow> out;
  if (!persona_) return out;
  for (const auto& c : persona_->components)
    for (const auto& k : c.classes) {
      CurationClassRow r;
      r.component = QString::fromStdString(c.component);
      r.label = QString::fromStdString(k.label);
      r.composite = k.label.find('/') != std::string::npos;
      r.masks = static_cast<int>(k.masks.size());
      r.pruned = k.pruned;
      r.frames = k.framesClassified;
      r.preferred = k.preferred;
      out.push_back(r);
    }
  return out;
}

const persona::PersonaClass* CurationSession::findClass(const QString& component,
                                                        const QString& label) const {
  if (!persona_) return nullptr;
  const persona::PersonaComponent* c = persona_->find(s(component));
  return c ? c->find(s(label)) : nullptr;
}

bool CurationSession::apply(const persona::CurationEdit& edit) {
  if (!ws_ || file_.isEmpty()) {
    emit message(Warning, tr("open a Persona first"));
    return false;
  }
  std::int64_t id = 0;
  if (!guarded(tr("Curation"), [&] { id = ws_->addCuration(s(file_), edit); })) return false;
  const bool ok = reload();
  if (ok)
    for (const auto& r : ws_->curationUndoStack(s(file_)))
      if (r.id == id) emit message(Info, QString::fromStdString(r.description));
  return ok;
}

namespace {
persona::CurationEdit make(persona::CurationEdit::Op op, const QString& component,
                           const QString& label, std::vector<int> masks, const QString& target) {
  persona::CurationEdit e;
  e.op = op;
  e.component = s(component);
  e.label = s(label);
  e.masks = std::move(masks);
  e.target = s(target);
  return e;
}
using Op = persona::CurationEdit::Op;
}  // namespace

bool CurationSession::deleteMask(const QString& component, const QString& label, int mask) {
  return apply(make(Op::DeleteMask, component, label, {mask}, {}));
}
bool CurationSession::moveMask(const QString& component, const QString& label, int mask,
                               const QString& to) {
  return apply(make(Op::MoveMask, component, label, {mask}, to));
}
bool CurationSession::mergeClasses(const QString& component, const QString& label,
                                   const QString& into) {
  return apply(make(Op::MergeClasses, component, label, {}, into));
}
bool CurationSession::splitClass(const QString& component, const QString& label,
                                 const std::vector<int>& masks, const QString& newLabel) {
  return apply(make(Op::SplitClass, component, label, masks, newLabel));
}
bool CurationSession::markPreferred(const QString& component, const QString& label, int mask) {
  return apply(make(Op::MarkPreferred, component, label,
                    mask >= 0 ? std::vector<int>{mask} : std::vector<int>{}, {}));
}
bool CurationSession::prune(double l3Fraction) {
  persona::CurationEdit e;
  e.op = Op::Prune;
  e.l3Fraction = l3Fraction;
  return apply(e);
}

std::vector<persona::PruneRemoval> CurationSession::prunePreview(double l3Fraction) const {
  if (!persona_) return {};
  persona::Persona copy = *persona_;
  try {
    return persona::prunePersona(copy, l3Fraction, true);
  } catch (const std::exception& e) {
    emit const_cast<CurationSession*>(this)->message(Error, QString::fromStdString(e.what()));
    return {};
  }
}

bool CurationSession::canUndo() const {
  return ws_ && !file_.isEmpty() && !ws_->curationUndoStack(s(file_)).empty();
}
bool CurationSession::canRedo() const {
  return ws_ && !file_.isEmpty() && !ws_->curationRedoStack(s(file_)).empty();
}

bool CurationSession::undo() {
  if (!canUndo()) return false;
  std::optional<persona::CurationRecord> r;
  if (!guarded(tr("Undo"), [&] { r = ws_->undoCuration(s(file_)); }) || !r) return false;
  emit message(Info, tr("undone: %1").arg(QString::fromStdString(r->description)));
  return reload();
}

bool CurationSession::redo() {
  if (!canRedo()) return false;
  std::optional<persona::CurationRecord> r;
  if (!guarded(tr("Redo"), [&] { r = ws_->redoCuration(s(file_)); }) || !r) return false;
  emit message(Info, tr("redone: %1").arg(QString::fromStdString(r->description)));
  return reload();
}

std::vector<persona::CurationRecord> CurationSession::history() const {
  if (!ws_ || file_.isEmpty()) return {};
  return ws_->curationEdits(s(file_));
}

std::optional<persona::Points2> CurationSession::maskInImage(
    const persona::PersonaMask& mask) const {
  const auto it = trackPoints_.find(mask.source.frame);
  if (it == trackPoints_.end() || it->second.size() != persona::ibug::kCount ||
      mask.vertices.size() < static_cast<std::size_t>(persona::ibug::kCount))
    return std::nullopt;
  persona::Points2 registered(persona::ibug::kCount);
  for (int i = 0; i < persona::ibug::kCount; ++i)
    registered[i] = persona::Point2(mask.vertices[i].x(), -mask.vertices[i].y());
  try {
    const auto fit = persona::procrustes(registered, it->second).to_from_from;
    persona::Points2 out;
    for (const auto& v : mask.vertices) out.push_back(fit.apply(persona::Point2(v.x(), -v.y())));
    return out;
  } catch (const persona::Error&) {
    return std::nullopt;
  }
}

bool CurationSession::unsaved() const {
  return persona_ && persona::personaIdentity(*persona_) != fileIdentity_;
}

bool CurationSession::save() {
  if (!ws_ || file_.isEmpty()) return false;
  // A Persona without edits has nothing stored to replay: the file already is the Persona.
  if (ws_->curationEdits(s(file_)).empty()) {
    emit message(Info, tr("%1: no curation edits to save").arg(file_));
    return true;
  }
  if (!guarded(tr("Save %1").arg(file_), [&] { fileIdentity_ = ws_->savePersona(s(file_)); }))
    return false;
  emit message(Info, tr("saved %1").arg(file_));
  emit saved(file_);
  emit personaChanged();
  return true;
}

}  // namespace studio
