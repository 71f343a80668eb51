// `persona prep --workspace`: manual corrections made in a studio workspace are applied
// when preprocessing runs again.
#include <QtTest>

#include "persona/prep/work_folder.h"
#include "persona/workspace/workspace.h"
#include "support/test_support.h"

using namespace persona;
using persona::test::runCli;
using persona::test::TempDir;

class TestCliPrepWorkspace : public QObject {
  Q_OBJECT
 private slots:
  void correctionsAreApplied() {
    TempDir dir;
    const auto db = dir.path / "db", work = dir.path / "work", ws = dir.path / "review.persona-ws";
    auto r = runCli({"synth", "--out", QString::fromStdString(db.string()), "--subjects", "1",
                     "--seed", "4", "--quiet", "--no-excluded"});
    QVERIFY2(r.exitCode == 0, qPrintable(r.err));
    r = runCli({"prep", "--db", QString::fromStdString(db.string()), "--out",
                QString::fromStdString(work.string()), "--quiet"});
    QVERIFY2(r.exitCode == 0, qPrintable(r.err));
    const ScanId happy = ScanId::parse("bs000_E_HAPPY_0"), anger = ScanId::parse("bs000_E_ANGER_0");
    const WorkFolder folder(work);
    const ScanResult before = readScanResult(folder.scanFile(happy));
    QVERIFY(before.status == ScanStatus::Accepted);
    const Point3 automatic = before.landmarks[ibug::kMouthLeft];
    const Point3 moved = automatic + Point3(2.5, -1.5, 0.0);
    {
      Workspace w = Workspace::create(ws, "tester");
      w.addSource(SourceKind::Database, db);
      w.moveLandmark(happy.stem(), ibug::kMouthLeft, moved, automatic, automatic);
      w.decide(anger.stem(), false, "lips occluded");
    }
    // The workspace names the database: --db can be left out.
    r = runCli({"prep", "--workspace", QString::fromStdString(ws.string()), "--out",
                QString::fromStdString(work.string()), "--quiet", "--json"});
    QVERIFY2(r.exitCode == 0, qPrintable(r.err));
    const ScanResult after = readScanResult(folder.scanFile(happy));
    QVERIFY(std::abs(after.landmarks[ibug::kMouthLeft].x() - moved.x()) < 1e-9);
    QVERIFY(std::abs(after.landmarks[ibug::kMouthLeft].y() - moved.y()) < 1e-9);
    QVERIFY(after.corrections ==
            std::vector<std::string>{"landmark " + std::to_string(ibug::kMouthLeft)});
    // The mask vertex of that landmark follows it.
    QVERIFY((after.mask[ibug::kMouthLeft].head<2>() - moved.head<2>()).norm() < 1e-9);
    const ScanResult rejected = readScanResult(folder.scanFile(anger));
    QVERIFY(rejected.status == ScanStatus::Rejected);
    bool manual = false;
    for (const auto& f : rejected.flags)
      manual |=
          f.code == "manual_reject" && QString::fromStdString(f.message).contains("lips occluded");
    QVERIFY(manual);
    // Other scans are untouched by the corrections.
    const ScanResult neutral = readScanResult(folder.scanFile(ScanId::parse("bs000_N_N_0")));
    QVERIFY(neutral.corrections.empty());
    QVERIFY(neutral.status == ScanStatus::Accepted);
  }
  void missingDatabase() {
    TempDir dir;
    const auto ws = dir.path / "empty.persona-ws";
    { Workspace::create(ws, "tester"); }
    const auto r = runCli({"prep", "--workspace", QString::fromStdString(ws.string()), "--out",
                           QString::fromStdString((dir.path / "w").string())});
    QCOMPARE(r.exitCode, 2);
    QVERIFY2(r.err.contains("--workspace that refers to a database"), qPrintable(r.err));
  }
};

QTEST_GUILESS_MAIN(TestCliPrepWorkspace)
#include "test_cli_prep_workspace.moc"
