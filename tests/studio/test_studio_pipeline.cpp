// The studio's Pipeline (persona_studio_logic, no display): each job gives the same files as
// the CLI command (train: the model byte-identical and report.json identical once its
// "seconds" timings are removed; build and drive: byte-identical Persona and keyframes files;
// neutral: the frames and confidence of `persona neutral --json`), adds its output to the
// workspace's sources, and a cancelled job leaves the event loop running, no file, no source
// and a consistent workspace. The Training view's data: the report's figures as training
// wrote them and the engine's projections.
#include <QSignalSpy>
#include <QTimer>
#include <QtTest>
#include <nlohmann/json.hpp>
#include <opencv2/videoio.hpp>

#include "persona/core/files.h"
#include "persona/learn/train_work.h"
#include "persona/persona/pipeline.h"
#include "pipeline.h"
#include "review_session.h"
#include "support/calibration_fixture.h"
#include "support/fake_plugin.h"
#include "support/pipeline_fixture.h"
#include "task_runner.h"
#include "training_data.h"

using namespace studio;
namespace fs = std::filesystem;
using persona::test::q;

namespace {
// report.json without its timings (the one thing two identical runs differ in).
nlohmann::json withoutTimings(const fs::path& report) {
  auto j = nlohmann::json::parse(persona::readTextFile(report));
  j.erase("seconds");
  for (auto& c : j["components"]) c.erase("seconds");
  return j;
}
}  // namespace

class TestStudioPipeline : public QObject {
  Q_OBJECT
  persona::test::PipelineFixture fx_;
  std::unique_ptr<ReviewSession> session_;
  std::unique_ptr<Pipeline> pipeline_;
  fs::path dir_;

  // Runs a started job to its end; returns its state.
  int finish(bool started) {
    if (!started) return -1;
    QSignalSpy ended(pipeline_.get(), &Pipeline::jobEnded);
    if (!ended.wait(600000)) return -2;
    const PipelineJob& j = pipeline_->jobs().back();
    if (j.state != PipelineJob::Finished) qWarning("%s", qPrintable(j.log.join('\n')));
    return ended.front().at(1).toInt();
  }
  bool hasSource(persona::SourceKind kind, const fs::path& file) const {
    for (const auto& p : session_->workspace()->sources(kind))
      if (fs::weakly_canonical(p) == fs::weakly_canonical(file)) return true;
    return false;
  }

 private slots:
  void initTestCase() {
    const QString error = fx_.make();
    QVERIFY2(error.isEmpty(), qPrintable(error));
  }

  void init() {
    static int n = 0;
    dir_ = fx_.tmp.path / ("case" + std::to_string(n++));
    fs::create_directories(dir_);
    session_ = std::make_unique<ReviewSession>();
    QVERIFY(session_->createWorkspace(q(dir_ / "p.persona-ws"), q(fx_.db), q(fx_.work)));
    QTRY_VERIFY_WITH_TIMEOUT(!session_->tasks()->busy(), 20000);
    pipeline_ = std::make_unique<Pipeline>(session_.get());
  }

  void cleanup() {
    pipeline_.reset();
    session_.reset();
  }

  void trainGivesTheCommandsModel() {
    const fs::path model = dir_ / "studio.model.json", report = dir_ / "studio.report";
    QCOMPARE(finish(pipeline_->train(q(fx_.work), q(model), q(report),
                                     persona::test::PipelineFixture::trainOptions())),
             int(PipelineJob::Finished));
    QVERIFY(hasSource(persona::SourceKind::Model, model));
    const fs::path cliModel = dir_ / "cli.model.json", cliReport = dir_ / "cli.report";
    const auto r = persona::test::runCli(
        persona::test::PipelineFixture::trainArguments(fx_.work, cliModel, cliReport));
    QVERIFY2(r.exitCode == 0, qPrintable(r.err));
    QVERIFY(persona::readBinaryFile(model) == persona::readBinaryFile(cliModel));
    QCOMPARE(withoutTimings(report / "report.json"), withoutTimings(cliReport / "report.json"));
    // The job's log has the outcome per component.
    QVERIFY(pipeline_->jobs().back().log.join('\n').contains("mouth: "));
    // With the nose base in the mouth's features, as train --mouth-nose.
    persona::TrainOptions nose = persona::test::PipelineFixture::trainOptions();
    nose.mouthNose = true;
    const fs::path noseModel = dir_ / "studio.nose.json", cliNoseModel = dir_ / "cli.nose.json";
    QCOMPARE(finish(pipeline_->train(q(fx_.work), q(noseModel), q(dir_ / "studio.nose"), nose)),
             int(PipelineJob::Finished));
    QStringList args =
        persona::test::PipelineFixture::trainArguments(fx_.work, cliNoseModel, dir_ / "cli.nose");
    args << "--mouth-nose";
    const auto rn = persona::test::runCli(args);
    QVERIFY2(rn.exitCode == 0, qPrintable(rn.err));
    QVERIFY(persona::readBinaryFile(noseModel) == persona::readBinaryFile(cliNoseModel));
    QVERIFY(persona::readBinaryFile(noseModel) != persona::readBinaryFile(model));
    QCOMPARE(persona::readModel(noseModel).components.front().contextPoints,
             persona::noseBasePoints());
    // With augmentation, inner-lip closure and another PCA variance (the Train dialog's other
    // options), as train --augment 2 --augment-lip-closure 0.5 --pca-variance 0.99.
    persona::TrainOptions augmented = persona::test::PipelineFixture::trainOptions();
    augmented.augment.copies = 2;
    augmented.augment.lipClosure = 0.5;
    augmented.pcaVariance = 0.99;
    const fs::path augModel = dir_ / "studio.aug.json", cliAugModel = dir_ / "cli.aug.json";
    QCOMPARE(finish(pipeline_->train(q(fx_.work), q(augModel), q(dir_ / "studio.aug"), augmented)),
             int(PipelineJob::Finished));
    args = persona::test::PipelineFixture::trainArguments(fx_.work, cliAugModel, dir_ / "cli.aug");
    args += {"--augment", "2", "--augment-lip-closure", "0.5", "--pca-variance", "0.99"};
    const auto ra = persona::test::runCli(args);
    QVERIFY2(ra.exitCode == 0, qPrintable(ra.err));
    QVERIFY(persona::readBinaryFile(augModel) == persona::readBinaryFile(cliAugModel));
    QVERIFY(persona::readBinaryFile(augModel) != persona::readBinaryFile(model));
    const persona::Model aug = persona::readModel(augModel);
    QCOMPARE(aug.provenance.pcaVariance, 0.99);
    QCOMPARE(aug.provenance.augment.copies, 2);
    QCOMPARE(aug.provenance.augment.lipClosure, 0.5);
  }

  void buildAndDriveGiveTheCommandsFiles() {
    const fs::path persona = dir_ / "studio.persona.json", keyframes = dir_ / "studio.kf.json";
    persona::BuildOptions bo;
    bo.neutral = persona::NeutralChoice::parse("0");
    QCOMPARE(finish(pipeline_->build(q(fx_.model), q(fx_.actor), q(persona), bo)),
             int(PipelineJob::Finished));
    const fs::path cliPersona = dir_ / "cli.persona.json", cliKeyframes = dir_ / "cli.kf.json";
    auto r = persona::test::runCli({"build", "--model", q(fx_.model), "--track", q(fx_.actor),
                                    "--out", q(cliPersona), "--neutral", "0", "--quiet"});
    QVERIFY2(r.exitCode == 0, qPrintable(r.err));
    QVERIFY(persona::readBinaryFile(persona) == persona::readBinaryFile(cliPersona));
    QVERIFY(hasSource(persona::SourceKind::Persona, persona));

    QCOMPARE(finish(pipeline_->drive(q(fx_.model), q(cliPersona), q(fx_.user), q(keyframes),
                                     persona::DriveOptions{})),
             int(PipelineJob::Finished));
    r = persona::test::runCli({"drive", "--model", q(fx_.model), "--persona", q(cliPersona),
                               "--track", q(fx_.user), "--out", q(cliKeyframes), "--quiet"});
    QVERIFY2(r.exitCode == 0, qPrintable(r.err));
    QVERIFY(persona::readBinaryFile(keyframes) == persona::readBinaryFile(cliKeyframes));
    QVERIFY(hasSource(persona::SourceKind::Keyframes, keyframes));
    // The sources list says what they hold.
    bool sawKeyframes = false;
    for (const auto& s : pipeline_->sources())
      if (s.kind == persona::SourceKind::Keyframes) {
        sawKeyframes = true;
        QVERIFY2(s.present && s.state.contains("keyframes of"), qPrintable(s.state));
      }
    QVERIFY(sawKeyframes);
  }

  // Track corrections in the workspace: the studio's build and drive apply them through the
  // engine's correctTrack, as `persona build/drive --corrections` applies the same corrections
  // written to a file (byte-identical Persona and keyframes), and they change the result.
  void correctedBuildAndDriveGiveTheCommandsFiles() {
    // Corrected through another connection to the file, as another studio window would.
    persona::Workspace editor = persona::Workspace::open(dir_ / "p.persona-ws", "tester");
    const auto* ws = session_->workspace();
    for (const fs::path& track : {fx_.actor, fx_.user}) {
      const persona::Track t = persona::readTrack(track);
      const persona::FaceTrack& face = t.faces.front();
      int corrected = 0;
      for (const auto& f : face.frames) {
        if (!f.success || f.index % 4 != 1) continue;
        const persona::Point2 p = f.points[48];
        editor.correctTrackPoint(track, face.id, f.index, 48, p + persona::Point2(3.0, -2.0), p, p);
        if (++corrected == 3) break;
      }
      QCOMPARE(corrected, 3);
    }
    const fs::path actorFix = dir_ / "actor.corrections.json",
                   userFix = dir_ / "user.corrections.json";
    persona::writeCorrections(actorFix, ws->trackCorrections(fx_.actor));
    persona::writeCorrections(userFix, ws->trackCorrections(fx_.user));

    const fs::path persona = dir_ / "studio.persona.json", keyframes = dir_ / "studio.kf.json";
    persona::BuildOptions bo;
    bo.neutral = persona::NeutralChoice::parse("0");
    QCOMPARE(finish(pipeline_->build(q(fx_.model), q(fx_.actor), q(persona), bo)),
             int(PipelineJob::Finished));
    const fs::path cliPersona = dir_ / "cli.persona.json", plain = dir_ / "plain.persona.json";
    auto r = persona::test::runCli({"build", "--model", q(fx_.model), "--track", q(fx_.actor),
                                    "--corrections", q(actorFix), "--out", q(cliPersona),
                                    "--neutral", "0", "--quiet"});
    QVERIFY2(r.exitCode == 0, qPrintable(r.err));
    QVERIFY(persona::readBinaryFile(persona) == persona::readBinaryFile(cliPersona));
    r = persona::test::runCli({"build", "--model", q(fx_.model), "--track", q(fx_.actor), "--out",
                               q(plain), "--neutral", "0", "--quiet"});
    QVERIFY2(r.exitCode == 0, qPrintable(r.err));
    QVERIFY(persona::readBinaryFile(persona) != persona::readBinaryFile(plain));

    QCOMPARE(finish(pipeline_->drive(q(fx_.model), q(cliPersona), q(fx_.user), q(keyframes),
                                     persona::DriveOptions{})),
             int(PipelineJob::Finished));
    const fs::path cliKeyframes = dir_ / "cli.kf.json", plainKeyframes = dir_ / "plain.kf.json";
    r = persona::test::runCli({"drive", "--model", q(fx_.model), "--persona", q(cliPersona),
                               "--track", q(fx_.user), "--corrections", q(userFix), "--out",
                               q(cliKeyframes), "--quiet"});
    QVERIFY2(r.exitCode == 0, qPrintable(r.err));
    QVERIFY(persona::readBinaryFile(keyframes) == persona::readBinaryFile(cliKeyframes));
    r = persona::test::runCli({"drive", "--model", q(fx_.model), "--persona", q(cliPersona),
                               "--track", q(fx_.user), "--out", q(plainKeyframes), "--quiet"});
    QVERIFY2(r.exitCode == 0, qPrintable(r.err));
    QVERIFY(persona::readBinaryFile(keyframes) != persona::readBinaryFile(plainKeyframes));
    // The keyframes record the corrections, so whoever reads them (the preview, Drive again)
    // works on the points they were driven from; uncorrected keyframes record none.
    const persona::DriveResult kf = persona::readKeyframes(keyframes);
    QVERIFY(kf.corrections);
    const persona::TrackCorrections userCorrections = ws->trackCorrections(fx_.user);
    QCOMPARE(kf.corrections->points.size(), userCorrections.points.size());
    QCOMPARE(kf.corrections->points.front().position, userCorrections.points.front().position);
    const persona::Track corrected =
        persona::correctTrack(persona::readTrack(fx_.user), userCorrections);
    QVERIFY(persona::serializeTrack(persona::readKeyframesTrack(fx_.user, kf)) ==
            persona::serializeTrack(corrected));
    QVERIFY(persona::serializeTrack(corrected) !=
            persona::serializeTrack(persona::readTrack(fx_.user)));
    const persona::DriveResult plainKf = persona::readKeyframes(plainKeyframes);
    QVERIFY(!plainKf.corrections);
    QVERIFY(persona::serializeTrack(persona::readKeyframesTrack(fx_.user, plainKf)) ==
            persona::serializeTrack(persona::readTrack(fx_.user)));
  }

  // Whom to follow by a click on a face of the first frame: the box of that face, tracked as
  // `persona track --face box=...` tracks it (byte-identical track files).
  void trackFollowsTheClickedFaceAsTheCommand() {
    const fs::path plugins = dir_ / "plugins", video = dir_ / "grey.avi";
    persona::test::writeFakePlugin(q(plugins), "two", "two-faces", -1);
    {
      cv::VideoWriter w(video.string(), cv::VideoWriter::fourcc('M', 'J', 'P', 'G'), 25,
                        {400, 300});
      for (int i = 0; i < 12; ++i) w.write(cv::Mat(300, 400, CV_8UC3, cv::Scalar(90, 100, 110)));
    }
    persona::TrackerChoice tracker;
    tracker.name = "two";
    tracker.dirs = {plugins};
    QCOMPARE(finish(pipeline_->detectFaces(q(video), 0, tracker)), int(PipelineJob::Finished));
    const auto& faces = pipeline_->faces().faces;
    QCOMPARE(faces.size(), std::size_t(2));
    QCOMPARE(faces[0].box.width, 120.0);  // largest first
    QCOMPARE(pipeline_->faces().image.width, 400);
    persona::TrackOptions o;
    QVERIFY(persona::followFaceAt(faces, 60, 140, o));  // inside the small left face
    QVERIFY(o.choice == persona::FaceChoice::NearestBox);
    QCOMPARE(o.box.x, 20.0);
    QCOMPARE(o.box.width, 80.0);
    persona::TrackOptions near;
    QVERIFY(persona::followFaceAt(faces, 390, 20, near));  // outside both: the nearest centre
    QCOMPARE(near.box.x, 220.0);
    const fs::path out = dir_ / "studio.track.json", cli = dir_ / "cli.track.json";
    QCOMPARE(finish(pipeline_->track(q(video), q(out), tracker, o)), int(PipelineJob::Finished));
    QVERIFY(hasSource(persona::SourceKind::Track, out));
    const auto r =
        persona::test::runCli({"track", q(video), "--out", q(cli), "--plugins", q(plugins),
                               "--plugin", "two", "--face", "box=20,100,80,80", "--quiet"});
    QVERIFY2(r.exitCode == 0, qPrintable(r.err));
    QVERIFY(persona::readBinaryFile(out) == persona::readBinaryFile(cli));
    // The left face was followed: its points lie in the left box.
    const persona::Track t = persona::readTrack(out);
    QCOMPARE(t.faces.size(), std::size_t(1));
    QVERIFY(t.faces[0].frames.front().points[0].x() < 120);

    // Picked in frame 6 instead: followed forward and backward from there, as
    // `persona track --face-at 6 --face box=...` does (byte-identical again).
    QCOMPARE(finish(pipeline_->detectFaces(q(video), 6, tracker)), int(PipelineJob::Finished));
    QCOMPARE(pipeline_->faces().frame, 6);
    persona::TrackOptions at6;
    QVERIFY(
        persona::followFaceAt(pipeline_->faces().faces, 60, 140, at6, pipeline_->faces().frame));
    QCOMPARE(at6.at, 6);
    const fs::path out6 = dir_ / "studio6.track.json", cli6 = dir_ / "cli6.track.json";
    QCOMPARE(finish(pipeline_->track(q(video), q(out6), tracker, at6)), int(PipelineJob::Finished));
    const auto r6 = persona::test::runCli({"track", q(video), "--out", q(cli6), "--plugins",
                                           q(plugins), "--plugin", "two", "--face-at", "6",
                                           "--face", "box=20,100,80,80", "--quiet"});
    QVERIFY2(r6.exitCode == 0, qPrintable(r6.err));
    QVERIFY(persona::readBinaryFile(out6) == persona::readBinaryFile(cli6));
    const persona::Track t6 = persona::readTrack(out6);
    QCOMPARE(t6.faces[0].successCount(), 12);
    QVERIFY(t6.faces[0].frames[6].source == persona::FrameSource::Detected);
    QVERIFY(t6.faces[0].frames[5].source == persona::FrameSource::Followed);  // backward
    for (const auto& f : t6.faces[0].frames) QVERIFY(f.points[0].x() < 120);

    // Through a tracker calibration (the Track dialog's Calibration): the same track as
    // `persona track --calibration` writes, and a calibration of another plugin fails the job.
    const fs::path calFile = dir_ / "two.calibration.json";
    persona::writeCalibration(calFile, persona::test::fakeTrackerCalibration("two"));
    persona::TrackerChoice calibrated = tracker;
    calibrated.calibration = calFile;
    const fs::path outC = dir_ / "studioC.track.json", cliC = dir_ / "cliC.track.json";
    QCOMPARE(finish(pipeline_->track(q(video), q(outC), calibrated, o)),
             int(PipelineJob::Finished));
    const auto rC = persona::test::runCli(
        {"track", q(video), "--out", q(cliC), "--plugins", q(plugins), "--plugin", "two", "--face",
         "box=20,100,80,80", "--calibration", q(calFile), "--quiet"});
    QVERIFY2(rC.exitCode == 0, qPrintable(rC.err));
    QVERIFY(persona::readBinaryFile(outC) == persona::readBinaryFile(cliC));
    QVERIFY(!persona::readTrack(outC).calibration.empty());
    persona::writeCalibration(calFile, persona::test::fakeTrackerCalibration("faceapi"));
    const fs::path outX = dir_ / "studioX.track.json";
    QCOMPARE(finish(pipeline_->track(q(video), q(outX), calibrated, o)), int(PipelineJob::Failed));
    QVERIFY(!fs::exists(outX));
  }

  void neutralIsTheCommands() {
    QCOMPARE(finish(pipeline_->estimateNeutral(q(fx_.user), q(fx_.model), -1,
                                               persona::NeutralChoice::parse("auto"))),
             int(PipelineJob::Finished));
    QCOMPARE(pipeline_->neutrals().size(), std::size_t(1));
    const auto r = persona::test::runCli(
        {"neutral", q(fx_.user), "--model", q(fx_.model), "--neutral", "auto", "--json"});
    QVERIFY2(r.exitCode == 0, qPrintable(r.err));
    const auto j = nlohmann::json::parse(r.out.toStdString())["faces"][0];
    const auto& n = *pipeline_->neutrals().front().estimate;
    QCOMPARE(n.info.frames, j["frames"].get<std::vector<int>>());
    QCOMPARE(n.confidence, j["confidence"].get<double>());
  }

  // A long job (training with many restarts) keeps the event loop running; cancelling it
  // writes nothing, adds no source and leaves the workspace consistent.
  void cancelledJobLeavesNothing() {
    const fs::path model = dir_ / "long.model.json", report = dir_ / "long.report";
    auto o = persona::test::PipelineFixture::trainOptions();
    o.restarts = 200;
    o.maxEpochs = 2000;
    int ticks = 0;
    QTimer timer;
    connect(&timer, &QTimer::timeout, [&] { ++ticks; });
    timer.start(10);
    QSignalSpy ended(pipeline_.get(), &Pipeline::jobEnded);
    QVERIFY(pipeline_->train(q(fx_.work), q(model), q(report), o));
    QTRY_VERIFY_WITH_TIMEOUT(ticks >= 20, 20000);  // the GUI thread is free during the job
    QVERIFY(pipeline_->busy());
    pipeline_->cancel();
    QVERIFY(ended.wait(60000));
    QCOMPARE(ended.front().at(1).toInt(), int(PipelineJob::Cancelled));
    QVERIFY(!pipeline_->busy());
    QVERIFY(!fs::exists(model));
    QVERIFY(!fs::exists(report));
    for (const auto& e : fs::directory_iterator(dir_))  // no temporary file left either
      QVERIFY2(e.path().filename().string().rfind("p.persona-ws", 0) == 0,
               e.path().string().c_str());
    QVERIFY(!hasSource(persona::SourceKind::Model, model));
    QCOMPARE(session_->workspace()->checkIntegrity(), std::string("ok"));
    QVERIFY(pipeline_->jobs().back().log.join('\n').contains("cancelled"));
  }

  // The Training view's data are the report's figures and the engine's projections.
  void trainingDataIsTheReportsAndTheEngines() {
    QCOMPARE(findReport(q(fx_.model)), q(fx_.report / "report.json"));
    TrainingData d;
    d.load(q(fx_.model), findReport(q(fx_.model)), q(fx_.work));
    const persona::TrainReport report = persona::readTrainReport(fx_.report / "report.json");
    const auto j = nlohmann::json::parse(persona::readTextFile(fx_.report / "report.json"));
    QCOMPARE(d.model().components.size(), j["components"].size());
    for (std::size_t k = 0; k < d.model().components.size(); ++k) {
      const auto* e = d.evaluation(k);
      QVERIFY(e);
      const auto& c = j["components"][k];
      QCOMPARE(e->component, c["component"].get<std::string>());
      QCOMPARE(e->accuracy, c["accuracy"].get<double>());
      QCOMPARE(e->cumulativeVariance, c["cumulative_variance"].get<std::vector<double>>());
      QCOMPARE(e->confusion, c["confusion"].get<std::vector<std::vector<int>>>());
      // Every sample of a learnt class, each at the model's own PCA coordinates.
      const auto samples = d.samples(k);
      QVERIFY(samples.size() > 20);
      const persona::ComponentModel& cm = d.model().components[k];
      for (const auto& s : samples)
        QVERIFY(std::find(cm.classes.begin(), cm.classes.end(), s.label) != cm.classes.end());
    }
    // A track frame in the plane is the classifier's coordinates of that frame.
    const auto frames = d.trackFrames(0, q(fx_.user));
    QVERIFY(!frames.empty());
    QVERIFY(frames.back().pcs.has_value());
    const persona::Track track = persona::readTrack(fx_.user);
    const persona::FrameClassifier fc(d.model());
    const auto neutral =
        persona::estimateNeutral(track.faces[0], d.model().reference, persona::NeutralChoice{});
    const Eigen::VectorXd v = fc.componentCoordinates(
        0, persona::toReferenceFrame(track.faces[0].frames.back().points, d.model().reference),
        neutral.info.points);
    QCOMPARE((*frames.back().pcs)(0), v(0));
    QCOMPARE((*frames.back().pcs)(1), v(1));
  }
};

QTEST_GUILESS_MAIN(TestStudioPipeline)
#include "test_studio_pipeline.moc"
