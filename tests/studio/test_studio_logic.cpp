// The studio's logic library without widgets or a display (persona_studio_logic: Qt6::Core
// and the engine): the review session lists a workspace's database joined with its work
// folder, classifies scans by the engine's review-status rule, announces every edit for an
// undo stack, and re-runs preprocessing of one scan without leaving a stale result when that
// scan can no longer be preprocessed. Every slot has its own copy of the database and work
// folder and its own workspace.
#include <QSignalSpy>
#include <QTemporaryDir>
#include <QtTest>
#include <memory>

#include "persona/core/files.h"
#include "persona/prep/work_folder.h"
#include "review_session.h"
#include "scan_table_model.h"
#include "task_runner.h"
#include "tiny_database.h"

using namespace studio;

class TestStudioLogic : public QObject {
  Q_OBJECT
  QTemporaryDir pristine_;
  std::vector<std::string> stems_;
  std::unique_ptr<QTemporaryDir> case_;
  std::filesystem::path db_, work_;
  std::unique_ptr<ReviewSession> session_;

  int rowOf(const char* stem) const { return session_->rowOf(QString::fromLatin1(stem)); }
  // Opens a new workspace on this slot's database and work folder; waits for the scan list.
  void openReview() {
    QSignalSpy rows(session_.get(), &ReviewSession::rowsChanged);
    const auto ws = std::filesystem::path(case_->path().toStdString()) / "review.persona-ws";
    QVERIFY(session_->createWorkspace(QString::fromStdString(ws.string()),
                                      QString::fromStdString(db_.string()),
                                      QString::fromStdString(work_.string())));
    QTRY_VERIFY_WITH_TIMEOUT(session_->rows().size() == stems_.size(), 20000);
  }
  // Runs rerunPreprocessing and waits for its task to end and the scan list to reload.
  void rerun(bool currentScanOnly) {
    QSignalSpy done(session_->tasks(), &TaskRunner::finished);
    QSignalSpy failed(session_->tasks(), &TaskRunner::failed);
    QVERIFY(session_->rerunPreprocessing(currentScanOnly));
    QTRY_VERIFY_WITH_TIMEOUT(done.count() + failed.count() > 0, 60000);
    QVERIFY2(failed.isEmpty(), failed.isEmpty() ? "" : qPrintable(failed.front().at(1).toString()));
    QTRY_VERIFY_WITH_TIMEOUT(!session_->tasks()->busy(), 20000);  // the reload that follows
    QTRY_VERIFY_WITH_TIMEOUT(session_->rows().size() == stems_.size(), 20000);
  }

 private slots:
  void initTestCase() {
    QVERIFY(pristine_.isValid());
    const std::filesystem::path root = pristine_.path().toStdString();
    stems_ = tiny::write(root / "db", root / "work");
    QCOMPARE(stems_.size(), std::size_t(6));
  }

  void init() {
    case_ = std::make_unique<QTemporaryDir>();
    QVERIFY(case_->isValid());
    const std::filesystem::path dir = case_->path().toStdString();
    const std::filesystem::path root = pristine_.path().toStdString();
    for (const char* d : {"db", "work"})
      std::filesystem::copy(root / d, dir / d, std::filesystem::copy_options::recursive);
    db_ = dir / "db";
    work_ = dir / "work";
    session_ = std::make_unique<ReviewSession>();
  }

  void cleanup() {
    session_.reset();
    case_.reset();
  }

  // Rows are the engine's review listing: preprocessed subject 1 has residuals, subject 2 none;
  // the table model shows them with the engine's status names.
  void listsScansWithResults() {
    openReview();
    QVERIFY(session_->rows()[rowOf("bs001_N_N_0")].residual.has_value());
    QVERIFY(session_->rows()[rowOf("bs001_N_N_0")].prep.has_value());
    QVERIFY(!session_->rows()[rowOf("bs002_N_N_0")].residual.has_value());
    ScanTableModel model(session_.get());
    QCOMPARE(model.rowCount(), int(stems_.size()));
    const QModelIndex status = model.index(rowOf("bs002_N_N_0"), ScanTableModel::Status);
    QCOMPARE(model.data(status, Qt::DisplayRole).toString(), QStringLiteral("automatic"));
    QCOMPARE(model.data(status, ScanTableModel::StatusRole).toInt(), int(ReviewStatus::Automatic));
    QCOMPARE(
        model
            .data(model.index(rowOf("bs002_N_N_0"), ScanTableModel::Preprocessing), Qt::DisplayRole)
            .toString(),
        QStringLiteral("not run"));
  }

  // Edits change the status by the engine's rule and are announced, with their scan, for that
  // scan's undo stack; the workspace's undo log is what undoEntries() lists.
  void editsAnnouncedAndClassified() {
    openReview();
    QSignalSpy committed(session_.get(), &ReviewSession::editCommitted);
    QSignalSpy changed(session_.get(), &ReviewSession::rowStatusChanged);
    QVERIFY(session_->selectScan(rowOf("bs001_N_N_0")));
    const PointRef nose{PointKind::Landmark, 30};
    const auto p = session_->pointPosition(nose);
    QVERIFY(p);
    QVERIFY(session_->movePoint(nose, *p + persona::Point3(1.5, 0, 0)));
    QVERIFY(session_->status(rowOf("bs001_N_N_0")) == ReviewStatus::Corrected);
    QVERIFY(session_->accept());
    QVERIFY(session_->status(rowOf("bs001_N_N_0")) == ReviewStatus::Accepted);
    QVERIFY(committed.count() == 2);
    QVERIFY(changed.count() == 2);
    const auto undo = session_->undoEntries();
    QCOMPARE(undo.size(), std::size_t(2));
    QCOMPARE(qint64(undo.back().id), committed.back().at(0).value<qint64>());
    // Undo is per scan: each edit names its scan, for the front end's stack of that scan.
    QCOMPARE(committed.back().at(2).toString(), QStringLiteral("bs001_N_N_0"));
    QCOMPARE(undo.back().scan, QStringLiteral("bs001_N_N_0"));
    session_->undoEdit(undo.back().id);
    QVERIFY(session_->status(rowOf("bs001_N_N_0")) == ReviewStatus::Corrected);
    QCOMPARE(session_->redoEntries().size(), std::size_t(1));
    QSignalSpy reset(session_.get(), &ReviewSession::undoLogReset);
    session_->closeWorkspace();
    QVERIFY(reset.count() == 1);
    QVERIFY(session_->undoEntries().empty());
  }

  // Re-running one scan that has become unreadable reports it and removes its earlier result
  // (the studio used to keep the stale file and show its figures as current).
  void rerunOfFailingScanLeavesNoStaleResult() {
    openReview();
    const auto id = persona::ScanId::parse("bs001_N_N_0");
    const auto resultFile = persona::WorkFolder(work_).scanFile(id);
    QVERIFY(std::filesystem::exists(resultFile));
    QVERIFY(session_->selectScan(rowOf("bs001_N_N_0")));
    // The scan's .pts now holds 3 points instead of 68.
    const auto pts = session_->scan()->files.pts;
    QVERIFY(!pts.empty());
    persona::writeFileAtomic(pts, "version: 1\nn_points: 3\n{\n1 2\n3 4\n5 6\n}\n");
    QSignalSpy messages(session_.get(), &ReviewSession::message);
    rerun(true);
    QVERIFY(!std::filesystem::exists(resultFile));
    bool reported = false;
    for (const auto& m : messages)
      reported = reported ||
                 (m.at(0).toInt() == ReviewSession::Warning &&
                  m.at(1).toString().contains(QString::fromStdString(pts.filename().string())));
    QVERIFY2(reported, "the failure was not reported naming the .pts file");
    QVERIFY(!session_->rows()[rowOf("bs001_N_N_0")].residual.has_value());
    // The other scans keep their results.
    QVERIFY(session_->rows()[rowOf("bs001_LFAU_12_0")].residual.has_value());
  }

  // Re-running one good scan writes the engine's result for it with the corrections applied.
  void rerunOfOneScanAppliesCorrection() {
    openReview();
    QVERIFY(session_->selectScan(rowOf("bs002_N_N_0")));  // not preprocessed yet
    QVERIFY(session_->reject(QStringLiteral("blurred")));
    rerun(true);
    const auto r = persona::readScanResult(
        persona::WorkFolder(work_).scanFile(persona::ScanId::parse("bs002_N_N_0")));
    QVERIFY(r.status == persona::ScanStatus::Rejected);
    QCOMPARE(r.flags.back().code, std::string("manual_reject"));
    QVERIFY(session_->rows()[rowOf("bs002_N_N_0")].prep.has_value());
  }
};

QTEST_GUILESS_MAIN(TestStudioLogic)
#include "test_studio_logic.moc"
