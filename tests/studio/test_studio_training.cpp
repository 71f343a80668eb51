// The Training mode and the Pipeline dock under Xvfb, on a small trained model: the charts'
// series hold the training report's figures (accuracy and acceptance level per component, the
// cumulative variance curve) and the engine's projections (one scatter series per class, the
// selected track frame); a build job started from the Pipeline shows up in the dock's sources.
// Screenshots for people: build/tests/studio-screenshots/training.png, pipeline.png.
#include <QApplication>
#include <QBarSeries>
#include <QBarSet>
#include <QChart>
#include <QDialog>
#include <QDockWidget>
#include <QDoubleSpinBox>
#include <QLabel>
#include <QLineEdit>
#include <QLineSeries>
#include <QListWidget>
#include <QPlainTextEdit>
#include <QScatterSeries>
#include <QScreen>
#include <QSignalSpy>
#include <QSpinBox>
#include <QTableWidget>
#include <QTemporaryDir>
#include <QTimer>
#include <QTreeWidget>
#include <QtTest>
#include <nlohmann/json.hpp>

#include "face_picker.h"
#include "main_window.h"
#include "mode_tabs.h"
#include "persona/core/files.h"
#include "persona/learn/train_work.h"
#include "persona/persona/pipeline.h"
#include "pipeline_panel.h"
#include "review_session.h"
#include "support/pipeline_fixture.h"
#include "support/studio_test.h"
#include "task_runner.h"
#include "training_mode.h"

using namespace studio;
namespace fs = std::filesystem;
using persona::test::q;

namespace {
const QString kScreenshots = persona::test::kStudioScreenshots;

template <class T>
T* seriesNamed(QChart* chart, const QString& name) {
  for (QAbstractSeries* s : chart->series())
    if (s->name() == name) return qobject_cast<T*>(s);
  return nullptr;
}
}  // namespace

class TestStudioTraining : public QObject {
  Q_OBJECT
  persona::test::PipelineFixture fx_;
  std::unique_ptr<MainWindow> w_;

  void grab(const QString& name) {
    QDir().mkpath(kScreenshots);
    QTest::qWait(300);
    QApplication::processEvents();
    const QImage shot = w_->screen()->grabWindow(w_->winId()).toImage();
    QVERIFY(!shot.isNull());
    QVERIFY(shot.save(kScreenshots + "/" + name));
  }

  // Shows a model and waits for it (it loads in the background).
  static bool show(TrainingMode* mode, const QString& model) {
    QSignalSpy shown(mode, &TrainingMode::modelShown);
    if (!mode->showModel(model)) return false;
    if (!shown.wait(60000)) return false;
    return shown.back().at(0).toString() == model && shown.back().at(1).toBool();
  }

 private slots:
  void initTestCase() {
    const QString error = fx_.make();
    QVERIFY2(error.isEmpty(), qPrintable(error));
    w_ = std::make_unique<MainWindow>();
    w_->resize(1600, 950);
    w_->show();
    QVERIFY(QTest::qWaitForWindowExposed(w_.get()));
    QVERIFY(w_->createWorkspace(q(fx_.tmp.path / "t.persona-ws"), q(fx_.db), q(fx_.work)));
    QTRY_VERIFY_WITH_TIMEOUT(!w_->session()->tasks()->busy(), 20000);
    QVERIFY(w_->session()->addSource(persona::SourceKind::Model, q(fx_.model)));
    QVERIFY(w_->session()->addSource(persona::SourceKind::Track, q(fx_.actor)));
    QVERIFY(w_->session()->addSource(persona::SourceKind::Track, q(fx_.user)));
  }

  void cleanupTestCase() { w_.reset(); }

  void trainingChartsHoldTheReportsFigures() {
    QVERIFY(w_->modes()->showMode("trainingMode"));
    auto* mode = w_->findChild<TrainingMode*>();
    QVERIFY(mode);
    QVERIFY(show(mode, q(fx_.model)));
    const auto report =
        nlohmann::json::parse(persona::readTextFile(fx_.report / "report.json"))["components"];
    // Accuracy and acceptance level per component, in %.
    auto* bars = seriesNamed<QBarSeries>(mode->accuracyChart(), "accuracy");
    QVERIFY(bars);
    QCOMPARE(bars->count(), 2);
    QBarSet* held = bars->barSets()[0];
    QBarSet* level = bars->barSets()[1];
    QCOMPARE(held->count(), int(report.size()));
    for (std::size_t k = 0; k < report.size(); ++k) {
      QCOMPARE(held->at(int(k)), 100.0 * report[k]["accuracy"].get<double>());
      QCOMPARE(level->at(int(k)),
               100.0 * persona::acceptanceLevel(report[k]["component"].get<std::string>()));
    }
    // Per component: the variance curve, the confusion matrix and the scatter.
    const persona::Dataset data = persona::buildDataset(persona::WorkFolder(fx_.work).loadAll());
    const persona::Model model = persona::readModel(fx_.model);
    for (int k = 0; k < int(report.size()); ++k) {
      mode->selectComponent(k);
      const auto& c = report[std::size_t(k)];
      auto* curve = seriesNamed<QLineSeries>(mode->varianceChart(), "cumulative variance");
      QVERIFY(curve);
      const auto cumulative = c["cumulative_variance"].get<std::vector<double>>();
      QCOMPARE(curve->count(), int(cumulative.size()));
      for (int i = 0; i < curve->count(); ++i) {
        QCOMPARE(curve->at(i).x(), double(i + 1));
        QCOMPARE(curve->at(i).y(), 100.0 * cumulative[std::size_t(i)]);
      }
      const auto confusion = c["confusion"].get<std::vector<std::vector<int>>>();
      QCOMPARE(mode->confusionTable()->rowCount(), int(confusion.size()));
      for (std::size_t t = 0; t < confusion.size(); ++t)
        for (std::size_t p = 0; p < confusion[t].size(); ++p)
          QCOMPARE(mode->confusionTable()->item(int(t), int(p))->text(),
                   confusion[t][p] ? QString::number(confusion[t][p]) : QString());
      // One series per class and the frame's; every sample at the engine's projection.
      const auto classes = c["classes"].get<std::vector<std::string>>();
      QCOMPARE(mode->scatterChart()->series().size(), qsizetype(classes.size() + 1));
      const auto samples = persona::projectDataset(model, std::size_t(k), data);
      int points = 0;
      for (const auto& cls : classes) {
        auto* s = seriesNamed<QScatterSeries>(mode->scatterChart(), QString::fromStdString(cls));
        QVERIFY(s);
        points += s->count();
      }
      QCOMPARE(points, int(samples.size()));
      auto* first = seriesNamed<QScatterSeries>(mode->scatterChart(),
                                                QString::fromStdString(samples.front().label));
      bool found = false;
      for (int i = 0; i < first->count(); ++i)
        found = found || (first->at(i).x() == samples.front().pc1 &&
                          first->at(i).y() == samples.front().pc2);
      QVERIFY(found);
    }
    // The selected frame of the user's track among the samples (the mouth).
    mode->selectComponent(0);
    QVERIFY(mode->showTrack(q(fx_.user)));
    mode->selectFrame(40);
    const persona::FrameClassifier fc(model);
    const auto frames = persona::projectTrack(fc, 0, persona::readTrack(fx_.user),
                                              fx_.user.string(), -1, persona::NeutralChoice{});
    auto* frame = seriesNamed<QScatterSeries>(mode->scatterChart(), "selected frame");
    QVERIFY(frame);
    QCOMPARE(frame->count(), 1);
    QCOMPARE(frame->at(0).x(), (*frames[40].pcs)(0));
    QCOMPARE(frame->at(0).y(), (*frames[40].pcs)(1));
    grab("training.png");
  }

  // The model, its report and the work folder are read off the GUI thread: "Loading …"
  // meanwhile, the event loop runs, and when the user switches quickly only the last choice
  // is shown (the earlier result, arriving later, is dropped). A model that cannot be read
  // says so.
  void trainingLoadsInTheBackgroundAndDropsStaleResults() {
    QVERIFY(w_->modes()->showMode("trainingMode"));
    auto* mode = w_->findChild<TrainingMode*>();
    QVERIFY(mode);
    const fs::path other = fx_.tmp.path / "other.model.json";
    fs::copy_file(fx_.model, other, fs::copy_options::overwrite_existing);
    QSignalSpy shown(mode, &TrainingMode::modelShown);
    QSignalSpy dropped(mode, &TrainingMode::loadDropped);
    int ticks = 0;
    QTimer timer;
    connect(&timer, &QTimer::timeout, [&ticks] { ++ticks; });
    timer.start(1);
    QVERIFY(mode->showModel(q(fx_.model)));
    QVERIFY(mode->loading());
    auto* summary = mode->findChild<QLabel*>("trainingSummary");
    QVERIFY(summary->text().startsWith("Loading"));
    QVERIFY(mode->showModel(q(other)));  // before the first has been shown
    QVERIFY(shown.wait(60000));
    QCOMPARE(shown.count(), 1);
    QCOMPARE(shown.front().at(0).toString(), q(other));
    QVERIFY(shown.front().at(1).toBool());
    QTRY_COMPARE_WITH_TIMEOUT(dropped.count(), 1, 60000);
    QCOMPARE(dropped.front().at(0).toString(), q(fx_.model));
    QTest::qWait(50);
    QCOMPARE(shown.count(), 1);  // the first never replaced the second
    QCOMPARE(mode->data().modelFile(), q(other));
    QVERIFY(!mode->loading());
    QVERIFY(ticks > 0);
    // Not a model: an error, and the view says so.
    const fs::path bad = fx_.tmp.path / "bad.model.json";
    persona::writeFileAtomic(bad, "{ not json");
    QVERIFY(mode->showModel(q(bad)));
    QVERIFY(shown.wait(60000));
    QCOMPARE(shown.back().at(1).toBool(), false);
    QVERIFY(summary->text().contains("could not be read"));
    QVERIFY(show(mode, q(fx_.model)));
    QCOMPARE(mode->data().modelFile(), q(fx_.model));
  }

  // A click on a face of the detected frame chooses it: its box is the follow start point.
  void facePickerChoosesTheClickedFace() {
    persona::FrameFaces frame;
    frame.image.width = 400;
    frame.image.height = 300;
    frame.image.rgb.assign(400 * 300 * 3, 100);
    persona::DetectedFace left, right;
    left.box = {20, 100, 80, 80};
    right.box = {220, 80, 120, 120};
    frame.faces = {right, left};
    frame.frame = 7;
    FacePicker picker;
    picker.resize(800, 400);  // the 4:3 frame letterboxed: bars left and right
    picker.setFrame(frame);
    picker.show();
    QVERIFY(QTest::qWaitForWindowExposed(&picker));
    QSignalSpy picked(&picker, &FacePicker::picked);
    QTest::mouseClick(&picker, Qt::LeftButton, {}, picker.toWidget(60, 140).toPoint());
    QCOMPARE(picked.count(), 1);
    QCOMPARE(picked.front().at(0).toInt(), 1);
    QVERIFY(picker.choice());
    QVERIFY(picker.choice()->choice == persona::FaceChoice::NearestBox);
    QCOMPARE(picker.choice()->box.x, 20.0);
    QCOMPARE(picker.choice()->box.width, 80.0);
    QCOMPARE(picker.choice()->at, 7);  // followed both ways from the frame it was picked in
    QCOMPARE(picker.frame(), 7);
    // On the bar beside the frame: nothing chosen anew.
    QTest::mouseClick(&picker, Qt::LeftButton, {}, QPoint(2, 2));
    QCOMPARE(picked.count(), 1);
  }

  void pipelineDockShowsJobsAndSources() {
    auto* panel = w_->findChild<PipelinePanel*>();
    QVERIFY(panel);
    panel->dock()->show();
    panel->dock()->raise();
    persona::BuildOptions bo;
    bo.neutral = persona::NeutralChoice::parse("0");
    const fs::path out = fx_.tmp.path / "gui.persona.json";
    QSignalSpy ended(panel->pipeline(), &Pipeline::jobEnded);
    QVERIFY(panel->pipeline()->build(q(fx_.model), q(fx_.actor), q(out), bo));
    QVERIFY(ended.wait(120000));
    QCOMPARE(ended.front().at(1).toInt(), int(PipelineJob::Finished));
    QVERIFY(fs::exists(out));
    // The job, its log, and the new Persona among the sources.
    QCOMPARE(panel->jobsView()->count(), 1);
    QVERIFY(panel->jobsView()->item(0)->text().contains("finished"));
    QVERIFY2(panel->jobLog()->toPlainText().contains("masks"),
             qPrintable(panel->jobLog()->toPlainText()));
    bool listed = false;
    for (int g = 0; g < panel->sourcesView()->topLevelItemCount(); ++g) {
      QTreeWidgetItem* group = panel->sourcesView()->topLevelItem(g);
      for (int i = 0; i < group->childCount(); ++i)
        listed = listed || (group->child(i)->text(0) == "gui.persona.json" &&
                            group->child(i)->text(1).contains("this model"));
    }
    QVERIFY(listed);
    grab("pipeline.png");
  }

  // The Train dialog as a user fills it: the copies' settings offered only with copies,
  // and the job trains the model train gives for the same options.
  void trainDialogTrainsAsTheCommand() {
    auto* panel = w_->findChild<PipelinePanel*>();
    QVERIFY(panel);
    const fs::path out = fx_.tmp.path / "dialog.model.json", cli = fx_.tmp.path / "cli.model.json";
    QString problem = "the Train dialog did not open";
    QTimer::singleShot(0, [&] {
      auto* d = qobject_cast<QDialog*>(QApplication::activeModalWidget());
      if (!d || d->objectName() != "trainDialog") return;  // the test fails on 'problem'
      auto* augment = d->findChild<QSpinBox*>("trainAugment");
      auto* closure = d->findChild<QDoubleSpinBox*>("trainLipClosure");
      auto* rotation = d->findChild<QDoubleSpinBox*>("trainAugmentRotation");
      auto* noise = d->findChild<QDoubleSpinBox*>("trainAugmentNoise");
      auto* restarts = d->findChild<QSpinBox*>("trainRestarts");
      auto* seed = d->findChild<QSpinBox*>("trainSeed");
      auto* variance = d->findChild<QDoubleSpinBox*>("trainPcaVariance");
      auto* model = d->findChild<QLineEdit*>("trainOut");
      auto* agreement = d->findChild<QDoubleSpinBox*>("trainEmotionAgreement");
      auto* epochs = d->findChild<QSpinBox*>("trainMaxEpochs");
      if (!augment || !closure || !rotation || !noise || !restarts || !seed || !variance ||
          !model || !agreement || !epochs) {
        problem = "a Train dialog field is missing";
        d->reject();
        return;
      }
      problem = augment->value() == 0 && !closure->isEnabled() && !rotation->isEnabled() &&
                        !noise->isEnabled()
                    ? QString()
                    : "augmentation settings offered without augmented copies";
      augment->setValue(2);
      if (!closure->isEnabled() || !rotation->isEnabled() || !noise->isEnabled())
        problem = "augmentation settings not offered with copies";
      rotation->setValue(6.0);
      noise->setValue(0.006);
      closure->setValue(0.5);
      restarts->setValue(1);
      seed->setValue(3);
      variance->setValue(0.99);
      agreement->setValue(0.5);
      epochs->setValue(120);
      model->setText(q(out));
      d->accept();
    });
    // Should the dialog not be found, it is closed all the same, so the test fails, not hangs.
    // The guard closes only the Train dialog, and only while the test waits for it to close:
    // once the job runs it has nothing left to guard.
    QTimer guard;
    guard.setSingleShot(true);
    connect(&guard, &QTimer::timeout, [] {
      auto* d = qobject_cast<QDialog*>(QApplication::activeModalWidget());
      if (d && d->objectName() == "trainDialog") d->reject();
    });
    guard.start(20000);
    QSignalSpy ended(panel->pipeline(), &Pipeline::jobEnded);
    panel->trainDialog();
    guard.stop();
    QVERIFY2(problem.isEmpty(), qPrintable(problem));
    QVERIFY(ended.wait(120000));
    QCOMPARE(ended.front().at(1).toInt(), int(PipelineJob::Finished));
    const auto r = persona::test::runCli({"train",
                                          "--work",
                                          q(fx_.work),
                                          "--out",
                                          q(cli),
                                          "--report",
                                          q(fx_.tmp.path / "cli.report"),
                                          "--restarts",
                                          "1",
                                          "--seed",
                                          "3",
                                          "--augment",
                                          "2",
                                          "--augment-rotation",
                                          "6",
                                          "--augment-noise",
                                          "0.006",
                                          "--augment-lip-closure",
                                          "0.5",
                                          "--pca-variance",
                                          "0.99",
                                          "--emotion-agreement",
                                          "0.5",
                                          "--max-epochs",
                                          "120",
                                          "--quiet"});
    QVERIFY2(r.exitCode == 0, qPrintable(r.err));
    QVERIFY(persona::readBinaryFile(out) == persona::readBinaryFile(cli));
    const persona::Model dialog = persona::readModel(out);
    QCOMPARE(dialog.provenance.augment.lipClosure, 0.5);
    QCOMPARE(dialog.provenance.augment.rotation, 6.0);
    QCOMPARE(dialog.provenance.augment.noise, 0.006);
    QCOMPARE(dialog.thresholds.emotionAgreement, 0.5);
  }
};

PERSONA_STUDIO_TEST_MAIN(TestStudioTraining, "Persona Studio Training Test")
#include "test_studio_training.moc"
