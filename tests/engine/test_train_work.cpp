// Training from a work folder as `persona train` and the studio's Pipeline run it
// (persona/learn/train_work.h): the report read back holds the figures training computed,
// and the database's samples projected into a component's principal components are the
// coordinates the classifier sees for the same points.
#include <QtTest>

#include "persona/core/error.h"
#include "persona/core/files.h"
#include "persona/learn/components.h"
#include "persona/learn/synthetic.h"
#include "persona/learn/train_work.h"
#include "persona/prep/work_folder.h"
#include "support/test_support.h"

using namespace persona;
namespace fs = std::filesystem;

class TestTrainWork : public QObject {
  Q_OBJECT
  test::TempDir tmp_;
  std::vector<ScanResult> scans_;

  static TrainOptions quick() {
    TrainOptions o;
    o.restarts = 1;
    o.maxEpochs = 100;
    o.seed = 2;
    return o;
  }

 private slots:
  void initTestCase() {
    SyntheticLandmarkOptions so;
    so.subjects = 8;
    scans_ = syntheticLandmarkResults(so);
    const WorkFolder work(tmp_.path / "work");
    for (const auto& s : scans_) {
      ensureDirectory(work.scanFile(s.id).parent_path());
      writeScanResult(work.scanFile(s.id), s);
    }
  }

  void emptyFolderIsRefused() {
    fs::create_directories(tmp_.path / "empty");
    test::expectError([&] { trainWorkFolder(tmp_.path / "empty", quick()); },
                      "not a preprocessing work folder", "empty");
    fs::create_directories(tmp_.path / "empty/scans");
    test::expectError([&] { trainWorkFolder(tmp_.path / "empty", quick()); },
                      "no preprocessing results", "empty");
  }

  void reportReadBackHoldsTrainingsFigures() {
    const WorkFolderTraining t = trainWorkFolder(tmp_.path / "work", quick());
    QVERIFY(t.state == WorkState::Missing);  // written without a prep run's summary.json
    QCOMPARE(t.warnings.size(), std::size_t(1));
    QCOMPARE(t.result.model.provenance.database, (tmp_.path / "work").string());
    writeTrainOutputs(t.result, tmp_.path / "m.json", tmp_.path / "report");
    QVERIFY(fs::exists(tmp_.path / "m.json") && fs::exists(tmp_.path / "report/report.html"));
    const TrainReport r = readTrainReport(tmp_.path / "report/report.json");
    QCOMPARE(r.scans, t.result.report.scans);
    QCOMPARE(r.testSubjects, t.result.report.testSubjects);
    QCOMPARE(r.components.size(), t.result.report.components.size());
    for (std::size_t k = 0; k < r.components.size(); ++k) {
      const ComponentEvaluation& a = r.components[k];
      const ComponentEvaluation& b = t.result.report.components[k];
      QCOMPARE(a.component, b.component);
      QCOMPARE(a.classes, b.classes);
      QCOMPARE(a.confusion, b.confusion);
      QCOMPARE(a.pcaDimensions, b.pcaDimensions);
      QCOMPARE(a.testSamples, b.testSamples);
      QVERIFY(qFuzzyCompare(a.accuracy + 1, b.accuracy + 1));
      QCOMPARE(a.cumulativeVariance.size(), b.cumulativeVariance.size());
      for (std::size_t i = 0; i < a.cumulativeVariance.size(); ++i)
        QVERIFY(qFuzzyCompare(a.cumulativeVariance[i], b.cumulativeVariance[i]));
    }
    // Not a report: refused naming the file.
    writeFileAtomic(tmp_.path / "bad.json", "{\"format\": \"persona-model\"}");
    test::expectError([&] { readTrainReport(tmp_.path / "bad.json"); }, "not a training report",
                      "bad.json");
  }

  void samplesAreTheClassifiersCoordinates() {
    const Model model = trainWorkFolder(tmp_.path / "work", quick()).result.model;
    const Dataset data = buildDataset(scans_);
    const FrameClassifier fc(model);
    for (std::size_t k = 0; k < model.components.size(); ++k) {
      const auto samples = projectDataset(model, k, data);
      const ComponentModel& cm = model.components[k];
      const Component& comp = *findComponent(cm.component);
      int expected = 0;
      for (const auto& s : data.scans) {
        const std::string label = componentLabel(
            comp, s.className, classMappingFromString(model.provenance.classMapping));
        expected += std::find(cm.classes.begin(), cm.classes.end(), label) != cm.classes.end();
      }
      QCOMPARE(int(samples.size()), expected);
      std::size_t i = 0;
      for (const auto& s : data.scans) {
        if (i == samples.size() || samples[i].scan != s.id.stem()) continue;
        const Eigen::VectorXd v =
            fc.componentCoordinates(k, s.points, data.neutrals.at(s.id.subject));
        QCOMPARE(samples[i].pc1, v(0));
        QCOMPARE(samples[i].pc2, v.size() > 1 ? v(1) : 0.0);
        ++i;
      }
      QCOMPARE(i, samples.size());
    }
  }
};

QTEST_GUILESS_MAIN(TestTrainWork)
#include "test_train_work.moc"
