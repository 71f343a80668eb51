#include "review_session.h"

#include "persona/core/error.h"
#include "persona/prep/preprocessor.h"
#include "persona/prep/work_folder.h"
#include "task_runner.h"
#include "user_name.h"

namespace studio {

QString toDisplay(ReviewStatus s) {
  return QString::fromUtf8(std::string(persona::reviewStatusName(s)).c_str());
}

namespace {
QString pointName(PointRef p) {
  if (p.kind == PointKind::Landmark)
    return QStringLiteral("landmark %1 (%2)")
        .arg(p.index)
        .arg(QString::fromStdString(persona::ibug::pointName(p.index)));
  return QStringLiteral("contour point %1").arg(p.index);
}
std::filesystem::path toPath(const QString& s) { return std::filesystem::path(s.toStdString()); }

QString describe(const persona::Edit& e) {
  return QStringLiteral("%1 %2").arg(QString::fromStdString(std::string(persona::toString(e.kind))),
                                     QString::fromStdString(e.scan));
}
}  // namespace

ReviewSession::ReviewSession(QObject* parent) : QObject(parent), tasks_(new TaskRunner(this)) {
  author_ = userName();
}

ReviewSession::~ReviewSession() {
  tasks_->cancel();
  tasks_->wait();
}

void ReviewSession::report(const std::exception& e, const QString& what) {
  emit message(Error, what + ": " + QString::fromUtf8(e.what()));
}

bool ReviewSession::createWorkspace(const QString& file, const QString& database,
                                    const QString& workFolder) {
  // Refused before the workspace file exists (it would otherwise be left behind).
  std::error_code ec;
  if (!database.isEmpty() && !std::filesystem::is_directory(toPath(database), ec)) {
    emit message(Error,
                 QStringLiteral("cannot create workspace %1: no such scan database folder %2")
                     .arg(file, database));
    return false;
  }
  return adopt(file, QStringLiteral("create"), [&] {
    auto ws = std::make_unique<persona::Workspace>(
        persona::Workspace::create(toPath(file), author_.toStdString()));
    if (!database.isEmpty()) ws->addSource(persona::SourceKind::Database, toPath(database));
    if (!workFolder.isEmpty()) ws->addSource(persona::SourceKind::WorkFolder, toPath(workFolder));
    return ws;
  });
}

bool ReviewSession::openWorkspace(const QString& file) {
  return adopt(file, QStringLiteral("open"), [&] {
    return std::make_unique<persona::Workspace>(
        persona::Workspace::open(toPath(file), author_.toStdString()));
  });
}

bool ReviewSession::adopt(const QString& file, const QString& verb,
                          const std::function<std::unique_ptr<persona::Workspace>()>& make) {
  std::unique_ptr<persona::Workspace> ws;
  try {
    ws = make();
  } catch (const std::exception& e) {
    report(e, QStringLiteral("cannot %1 workspace").arg(verb));
    return false;
  }
  closeWorkspace();
  ws_ = std::move(ws);
  emit message(Info, QStringLiteral("%1 workspace %2")
                         .arg(verb == QLatin1String("open") ? "opened" : "created", file));
  for (const auto& src : ws_->sources())
    emit message(Info, QStringLiteral("workspace %1: %2")
                           .arg(QString::fromUtf8(std::string(persona::toString(src.kind)).c_str()),
                                QString::fromStdString(src.path.string())));
  emit undoLogReset();
  emit workspaceChanged();
  reloadDatabase();
  return true;
}

bool ReviewSession::addSource(persona::SourceKind kind, const QString& path) {
  if (!ws_ || path.isEmpty()) return false;
  try {
    ws_->addSource(kind, toPath(path));
  } catch (const std::exception& e) {
    report(e, QStringLiteral("cannot add %1").arg(path));
    return false;
  }
  emit message(Info,
               QStringLiteral("added %1 %2")
                   .arg(QString::fromUtf8(std::string(persona::toString(kind)).c_str()), path));
  if (kind == persona::SourceKind::Database || kind == persona::SourceKind::WorkFolder)
    reloadDatabase();
  return true;
}

void ReviewSession::closeWorkspace() {
  if (!ws_) return;
  tasks_->cancel();
  tasks_->wait();
  ws_.reset();
  emit undoLogReset();
  rows_.clear();
  reviews_.clear();
  scan_.reset();
  current_ = -1;
  selected_ = {};
  emit rowsChanged();
  emit scanChanged();
  emit workspaceChanged();
}

std::vector<UndoEntry> ReviewSession::undoEntries() { return undoLog(false); }
std::vector<UndoEntry> ReviewSession::redoEntries() { return undoLog(true); }

std::vector<UndoEntry> ReviewSession::undoLog(bool redo) {
  std::vector<UndoEntry> out;
  if (!ws_) return out;
  try {
    for (const auto& e : redo ? ws_->redoStack() : ws_->undoStack())
      out.push_back({e.id, describe(e), QString::fromStdString(e.scan)});
  } catch (const std::exception& e) {
    report(e, QStringLiteral("cannot read the undo log"));
  }
  return out;
}

void ReviewSession::reloadDatabase() {
  if (!ws_) return;
  const auto db = ws_->database();
  const auto work = ws_->workFolder();
  if (db.empty()) {
    emit message(Warning, QStringLiteral("the workspace names no scan database"));
    return;
  }
  const bool started = tasks_->start(
      QStringLiteral("Opening scan database"),
      [db, work](const persona::Progress& progress) -> std::any {
        return persona::listForReview(db, work, progress);
      },
      [this](std::any value) {
        auto l = std::any_cast<persona::ReviewListing>(std::move(value));
        rows_.clear();
        for (const auto& e : l.scans) {
          ScanRow r;
          r.files = e.files;
          r.stem = QString::fromStdString(e.files.id.stem());
          r.subject = QString::fromStdString(e.files.id.subjectName());
          r.className = QString::fromStdString(e.files.id.className());
          r.category = r.className.section('_', 0, 0);
          r.residual = e.registrationResidual;
          r.prep = e.prep;
          rows_.push_back(std::move(r));
        }
        reviews_ = ws_ ? ws_->reviews() : decltype(reviews_){};
        const QString previous = scan_ ? QString::fromStdString(scan_->files.id.stem()) : QString();
        scan_.reset();
        current_ = -1;
        for (const auto& e : l.errors) emit message(Warning, QString::fromStdString(e));
        emit message(
            Info,
            QStringLiteral("%1 (%2 skipped: rotations, occlusions, unknown names), %3 preprocessed")
                .arg(rows_.size() == 1 ? QStringLiteral("1 scan")
                                       : QStringLiteral("%1 scans").arg(rows_.size()))
                .arg(l.skipped.size())
                .arg(l.preprocessed));
        emit rowsChanged();
        // Stay on the scan under review (it may have new preprocessing results).
        if (const int row = rowOf(previous); row >= 0)
          selectScan(row);
        else
          emit scanChanged();
      });
  if (!started)
    emit message(Warning, QStringLiteral("another operation is running; try again when it ends"));
}

bool ReviewSession::rerunPreprocessing(bool currentScanOnly) {
  if (!ws_) return false;
  const auto work = ws_->workFolder();
  if (work.empty()) {
    emit message(Warning,
                 QStringLiteral(
                     "the workspace has no work folder: add one (File > Add to workspace) first"));
    return false;
  }
  if (currentScanOnly && !scan_) {
    emit message(Warning, QStringLiteral("open a scan first"));
    return false;
  }
  persona::ScanListing listing;
  if (currentScanOnly)
    listing.scans.push_back(scan_->files);
  else
    for (const auto& r : rows_) listing.scans.push_back(r.files);
  persona::Corrections corrections;
  try {
    corrections = ws_->corrections();
  } catch (const std::exception& e) {
    report(e, QStringLiteral("cannot read the corrections"));
    return false;
  }
  const bool started = tasks_->start(
      currentScanOnly
          ? QStringLiteral("Re-running preprocessing on %1")
                .arg(QString::fromStdString(scan_->files.id.stem()))
          : QStringLiteral("Re-running preprocessing on %1 scans").arg(listing.scans.size()),
      [listing, corrections, work, currentScanOnly](const persona::Progress& progress) -> std::any {
        const persona::Preprocessor preprocessor;
        const persona::WorkFolder folder(work);
        persona::PrepSummary summary;
        if (currentScanOnly) {
          // One scan: its result file only (the batch summary stays as the last full run wrote
          // it); a scan that fails loses its earlier result.
          const auto& files = listing.scans.front();
          progress.report(0.1, files.id.stem());
          summary.items.push_back(
              persona::preprocessScan(files, folder, preprocessor, corrections));
          progress.report(1.0, "done");
          return summary;
        }
        try {
          return persona::preprocessDatabase(listing, folder, preprocessor, corrections, 0,
                                             progress);
        } catch (const persona::Cancelled&) {
          summary.cancelled = true;  // the scans done so far are kept
          return summary;
        }
      },
      [this](std::any value) {
        const auto s = std::any_cast<persona::PrepSummary>(std::move(value));
        using O = persona::PrepItem::Outcome;
        for (const auto& item : s.items)
          if (item.outcome == O::Failed)
            emit message(Warning, QStringLiteral("%1: %2").arg(QString::fromStdString(item.scan),
                                                               QString::fromStdString(item.error)));
        emit message(s.cancelled ? Warning : Info,
                     QStringLiteral("preprocessing %1: %2 accepted, %3 rejected, %4 failed")
                         .arg(s.cancelled ? QStringLiteral("cancelled (results so far kept)")
                                          : QStringLiteral("done"))
                         .arg(s.count(O::Accepted))
                         .arg(s.count(O::Rejected))
                         .arg(s.count(O::Failed)));
        reloadDatabase();
      });
  if (!started)
    emit message(Warning, QStringLiteral("another operation is running; try again when it ends"));
  return started;
}

ReviewStatus ReviewSession::status(int row) const {
  if (row < 0 || row >= static_cast<int>(rows_.size())) return ReviewStatus::Automatic;
  const auto it = reviews_.find(rows_[static_cast<std::size_t>(row)].stem.toStdString());
  return it == reviews_.end() ? ReviewStatus::Automatic : persona::reviewStatus(it->second);
}

int ReviewSession::rowOf(const QString& stem) const {
  for (std::size_t i = 0; i < rows_.size(); ++i)
    if (rows_[i].stem == stem) return static_cast<int>(i);
  return -1;
}

bool ReviewSession::selectScan(int row) {
  if (row < 0 || row >= static_cast<int>(rows_.size()) || !ws_) return false;
  if (row == current_ && scan_) return true;
  const ScanRow& r = rows_[static_cast<std::size_t>(row)];
  try {
    auto v = std::make_unique<persona::ScanView>(persona::loadScanView(r.files, ws_->workFolder()));
    v->applyReview(ws_->review(r.stem.toStdString()));
    for (const auto& w : v->warnings) emit message(Warning, QString::fromStdString(w));
    if (v->landmarkSource == persona::LandmarkSource::None)
      emit message(Warning,
                   QStringLiteral("%1: no automatic landmarks (not preprocessed and no .pts file)")
                       .arg(r.stem));
    scan_ = std::move(v);
    current_ = row;
  } catch (const std::exception& e) {
    report(e, QStringLiteral("cannot load %1").arg(r.stem));
    return false;
  }
  selected_ = {};
  emit scanChanged();
  emit selectedPointChanged(selected_);
  return true;
}

persona::ScanReview ReviewSession::currentReview() const {
  if (current_ < 0) return {};
  const auto it = reviews_.find(rows_[static_cast<std::size_t>(current_)].stem.toStdString());
  return it == reviews_.end() ? persona::ScanReview{} : it->second;
}

void ReviewSession::selectPoint(PointRef p) {
  if (p == selected_) return;
  selected_ = p;
  emit selectedPointChanged(p);
}

std::optional<persona::Point3> ReviewSession::pointPosition(PointRef p) const {
  if (!scan_ || p.index < 0) return std::nullopt;
  const auto& pts = p.kind == PointKind::Landmark ? scan_->landmarks : scan_->contour;
  if (p.index >= static_cast<int>(pts.size()) ||
      !pts[static_cast<std::size_t>(p.index)].allFinite())
    return std::nullopt;
  return pts[static_cast<std::size_t>(p.index)];
}

bool ReviewSession::commit(const QString& description, const std::function<std::int64_t()>& edit) {
  if (!ws_ || !scan_) {
    emit message(Warning, QStringLiteral("open a scan first"));
    return false;
  }
  const std::string stem = scan_->files.id.stem();
  std::int64_t id = 0;
  try {
    id = edit();
  } catch (const std::exception& e) {
    report(e, QStringLiteral("edit not saved"));
    return false;
  }
  emit editCommitted(id, description + " · " + QString::fromStdString(stem),
                     QString::fromStdString(stem));
  refresh(stem);
  emit message(Info,
               QStringLiteral("saved: %1 of %2").arg(description, QString::fromStdString(stem)));
  return true;
}

bool ReviewSession::movePoint(PointRef p, const persona::Point3& value) {
  if (!scan_ || !p.valid()) return false;
  const auto before = pointPosition(p);
  const auto& autos =
      p.kind == PointKind::Landmark ? scan_->automaticLandmarks : scan_->automaticContour;
  std::optional<persona::Point3> automatic;
  if (p.index < static_cast<int>(autos.size()))
    automatic = autos[static_cast<std::size_t>(p.index)];
  const std::string stem = scan_->files.id.stem();
  return commit(QStringLiteral("move %1").arg(pointName(p)), [&] {
    return p.kind == PointKind::Landmark
               ? ws_->moveLandmark(stem, p.index, value, before, automatic)
               : ws_->moveContourPoint(stem, p.index, value, before, automatic);
  });
}

bool ReviewSession::movePointToPixel(PointRef p, QPointF pixel) {
  if (!scan_) return false;
  const auto c = scan_->nearestToPixel({pixel.x(), pixel.y()});
  if (!c) {
    emit message(Warning, QStringLiteral("no surface under that point"));
    return false;
  }
  return movePointToCell(p, *c);
}

bool ReviewSession::movePointToCell(PointRef p, std::size_t cell) {
  if (!scan_ || cell >= scan_->grid.size() || scan_->grid.isHole(cell)) return false;
  return movePoint(p, scan_->cellPoint(cell));
}

bool ReviewSession::accept() {
  if (!scan_) return false;
  const std::string stem = scan_->files.id.stem();
  return commit(QStringLiteral("accept"), [&] { return ws_->decide(stem, true); });
}

bool ReviewSession::reject(const QString& reason) {
  if (!scan_) return false;
  if (reason.trimmed().isEmpty()) {
    emit message(Warning, QStringLiteral("give a reason for the rejection"));
    return false;
  }
  const std::string stem = scan_->files.id.stem();
  return commit(QStringLiteral("reject (%1)").arg(reason.trimmed()),
                [&] { return ws_->decide(stem, false, reason.trimmed().toStdString()); });
}

bool ReviewSession::resetToAutomatic() {
  if (!scan_) return false;
  const std::string stem = scan_->files.id.stem();
  return commit(QStringLiteral("reset to automatic"), [&] { return ws_->resetToAutomatic(stem); });
}

bool ReviewSession::addNote(const QString& note) {
  if (!scan_ || note.trimmed().isEmpty()) return false;
  const std::string stem = scan_->files.id.stem();
  return commit(QStringLiteral("note"),
                [&] { return ws_->addNote(stem, note.trimmed().toStdString()); });
}

std::vector<persona::Edit> ReviewSession::currentEdits() const {
  if (!ws_ || !scan_) return {};
  try {
    return ws_->edits(scan_->files.id.stem());
  } catch (const std::exception&) {
    return {};
  }
}

void ReviewSession::refresh(const std::string& stem) {
  try {
    reviews_[stem] = ws_->review(stem);
  } catch (const std::exception& e) {
    report(e, QStringLiteral("cannot read the workspace"));
    return;
  }
  const int row = rowOf(QString::fromStdString(stem));
  if (row >= 0) emit rowStatusChanged(row);
  if (scan_ && scan_->files.id.stem() == stem) {
    scan_->applyReview(reviews_[stem]);
    emit pointsChanged();
  } else if (row >= 0) {
    selectScan(row);  // show the scan whose edit was undone or redone
  }
}

void ReviewSession::undoEdit(std::int64_t id) { replay(id, true); }
void ReviewSession::redoEdit(std::int64_t id) { replay(id, false); }

void ReviewSession::replay(std::int64_t id, bool undo) {
  if (!ws_) return;
  const QString verb = undo ? QStringLiteral("undo") : QStringLiteral("redo");
  try {
    // Undo is per scan: the scan of the command's edit.
    const auto target = ws_->edit(id);
    if (!target) return;
    const auto e = undo ? ws_->undo(target->scan) : ws_->redo(target->scan);
    if (!e) return;
    if (e->id != id)
      emit message(
          Warning,
          QStringLiteral("%1 log out of step (edit %2, expected %3)").arg(verb).arg(e->id).arg(id));
    refresh(e->scan);
    emit message(Info, QStringLiteral("%1: %2 of %3")
                           .arg(undo ? "undone" : "redone",
                                QString::fromStdString(std::string(persona::toString(e->kind))),
                                QString::fromStdString(e->scan)));
  } catch (const std::exception& e) {
    report(e, verb + QStringLiteral(" failed"));
  }
}

}  // namespace studio
