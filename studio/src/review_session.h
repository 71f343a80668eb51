#pragma once
// The studio's logic without widgets (persona_studio_logic: Qt6::Core and the engine only):
// the open workspace, the scan database listing (persona::listForReview), the scan under
// review and every edit (each committed to the workspace when made; editCommitted() and
// undoLogReset() let a front end mirror the workspace's persisted undo log, which is per
// scan, as the widget app's UndoHistory does on one QUndoStack per scan in a QUndoGroup whose
// active stack is the open scan's). Panels observe it through signals and act through its
// methods; errors become message(), never a throw.
#include <QObject>
#include <QPointF>
#include <QString>
#include <functional>
#include <map>
#include <memory>
#include <optional>
#include <vector>

#include "persona/prep/scan_result.h"
#include "persona/scan/bosphorus.h"
#include "persona/workspace/review_listing.h"
#include "persona/workspace/scan_view.h"
#include "persona/workspace/workspace.h"
#include "point_ref.h"

namespace studio {

class TaskRunner;

// The rule is the engine's (persona::reviewStatus); the studio only names it.
using ReviewStatus = persona::ReviewStatus;
QString toDisplay(ReviewStatus s);

// One row of persona::listForReview with the names the panels show.
struct ScanRow {
  persona::ScanFiles files;
  QString stem, subject, category, className;
  std::optional<double> residual;           // registration residual from preprocessing
  std::optional<persona::ScanStatus> prep;  // preprocessing's own verdict
};

// One edit of the workspace's undo log, as a front end lists it.
struct UndoEntry {
  std::int64_t id = 0;
  QString text;
  QString scan;  // the scan's stem: undo is per scan
};

class ReviewSession : public QObject {
  Q_OBJECT
 public:
  enum Level { Info, Warning, Error };

  explicit ReviewSession(QObject* parent = nullptr);
  ~ReviewSession() override;

  TaskRunner* tasks() const { return tasks_; }
  bool hasWorkspace() const { return ws_ != nullptr; }
  const persona::Workspace* workspace() const { return ws_.get(); }
  QString author() const { return author_; }

  // Create/open a workspace, then list its database on a worker thread (rowsChanged).
  bool createWorkspace(const QString& file, const QString& database, const QString& workFolder);
  bool openWorkspace(const QString& file);
  void closeWorkspace();
  void reloadDatabase();
  // Refers the workspace to a work folder, model, track or Persona (a new database or work
  // folder reloads the scan list).
  bool addSource(persona::SourceKind kind, const QString& path);
  // Runs `persona prep` again with the workspace's corrections, on a worker thread, into the
  // workspace's work folder: the current scan only (persona::preprocessScan: a scan that fails
  // loses its earlier result), or every scan (persona::preprocessDatabase, which also rewrites
  // the work folder's summary.json). The scan list and the current scan reload afterwards.
  bool rerunPreprocessing(bool currentScanOnly);

  const std::vector<ScanRow>& rows() const { return rows_; }
  ReviewStatus status(int row) const;
  int rowOf(const QString& stem) const;

  // Loads a scan (synchronously: it is meant to take well under half a second).
  bool selectScan(int row);
  int currentRow() const { return current_; }
  const persona::ScanView* scan() const { return scan_.get(); }
  persona::ScanReview currentReview() const;

  PointRef selectedPoint() const { return selected_; }
  void selectPoint(PointRef p);
  // Effective position of a point of the current scan, if it has one.
  std::optional<persona::Point3> pointPosition(PointRef p) const;

  // Edits of the current scan; each is committed before returning true.
  bool movePoint(PointRef p, const persona::Point3& value);
  bool movePointToPixel(PointRef p, QPointF pixel);  // snaps to the surface
  bool movePointToCell(PointRef p, std::size_t cell);
  bool accept();
  bool reject(const QString& reason);
  bool resetToAutomatic();
  bool addNote(const QString& note);
  std::vector<persona::Edit> currentEdits() const;

  // The workspace's undo log (all scans): active edits oldest first, and undone edits next
  // redo first.
  // (An unreadable log is reported by message() and lists nothing.)
  std::vector<UndoEntry> undoEntries();
  std::vector<UndoEntry> redoEntries();
  // Replay the workspace's undo/redo of edit 'id' (the one a front end's undo stack names) on
  // that edit's scan (persona::Workspace::undo(scan)).
  void undoEdit(std::int64_t id);
  void redoEdit(std::int64_t id);

 signals:
  void workspaceChanged();
  void rowsChanged();
  void rowStatusChanged(int row);
  void scanChanged();
  void pointsChanged();
  void selectedPointChanged(studio::PointRef p);
  void message(int level, const QString& text);
  // A new edit of scan 'scan' (its stem) was committed (push it on that scan's undo stack).
  void editCommitted(qint64 id, const QString& text, const QString& scan);
  // The undo log was replaced (workspace opened or closed): rebuild from undoEntries() and
  // redoEntries().
  void undoLogReset();

 private:
  bool adopt(const QString& file, const QString& verb,
             const std::function<std::unique_ptr<persona::Workspace>()>& make);
  bool commit(const QString& description, const std::function<std::int64_t()>& edit);
  void refresh(const std::string& stem);
  std::vector<UndoEntry> undoLog(bool redo);
  void replay(std::int64_t id, bool undo);
  void report(const std::exception& e, const QString& what);

  QString author_;
  std::unique_ptr<persona::Workspace> ws_;
  std::vector<ScanRow> rows_;
  std::map<std::string, persona::ScanReview> reviews_;
  std::unique_ptr<persona::ScanView> scan_;
  int current_ = -1;
  PointRef selected_;
  TaskRunner* tasks_;
};

}  // namespace studio
