// The Preview mode's logic without a display: PreviewSession on a workspace with a Persona and
// keyframes made from synthetic performances (preview_fixture.h): inputs resolved from the
// keyframes, positions, stepping, the driver, playback at the video's rate, the actor choice
// and avatar masks the engine's planPreview gives; VideoFrames decoding ahead and jumping
// back; the keyframes of a new user neutral equal `persona drive --neutral N --smooth S`'s.
#include <QSignalSpy>
#include <QtTest>
#include <atomic>
#include <thread>

#include "persona/avatar/preview.h"
#include "persona/track/follow.h"
#include "preview_session.h"
#include "review_session.h"
#include "support/preview_fixture.h"
#include "task_runner.h"

using namespace studio;
namespace fs = std::filesystem;
using persona::test::q;

namespace {
QString qs(const fs::path& p) { return QString::fromStdString(p.string()); }

}  // namespace

class TestStudioPreviewLogic : public QObject {
  Q_OBJECT
  persona::test::TempDir tmp_;
  persona::test::PreviewFixture fx_;
  std::unique_ptr<ReviewSession> review_;
  std::unique_ptr<PreviewSession> preview_;

 private slots:
  void initTestCase() {
    QString error;
    QVERIFY2(persona::test::makePreviewFixture(tmp_.path, fx_, error), qPrintable(error));
  }

  void init() {
    review_ = std::make_unique<ReviewSession>();
    QVERIFY(review_->openWorkspace(qs(fx_.workspace)));
    preview_ = std::make_unique<PreviewSession>(review_.get());
  }

  void cleanup() {
    review_->tasks()->wait();
    preview_.reset();
    review_.reset();
  }

  void inputsFromTheKeyframes() {
    QCOMPARE(preview_->keyframesFiles(), QStringList{qs(fx_.keyframes)});
    QSignalSpy loaded(preview_.get(), &PreviewSession::loaded);
    QVERIFY(preview_->load(qs(fx_.keyframes)));
    QVERIFY(loaded.wait(20000));
    const PreviewInputs* in = preview_->inputs();
    QCOMPARE(in->personaFile, qs(fx_.persona));
    QCOMPARE(in->trackFile, qs(fx_.userTrack));
    QCOMPARE(in->userVideo, qs(fx_.userVideo));
    QCOMPARE(in->actorVideo, qs(fx_.actorVideo));
    QCOMPARE(in->modelFile, qs(fx_.model));
    const persona::DriveResult kf = persona::readKeyframes(fx_.keyframes);
    QCOMPARE(preview_->frameCount(), static_cast<int>(kf.frames.size()));
    QVERIFY(kf.keyframeCount() > 0);
    QCOMPARE(preview_->fps(), 10.0);
  }

  void inputsFoundInTheWorkspace() {
    // Keyframes whose Persona was moved: the workspace's Persona of the same identity is used.
    const fs::path moved = tmp_.path / "moved";
    fs::create_directories(moved);
    fs::copy_file(fx_.persona, moved / "actor.persona.json", fs::copy_options::overwrite_existing);
    std::string text = persona::readTextFile(fx_.keyframes);
    const std::string from = fx_.persona.string();
    text.replace(text.find(from), from.size(), (tmp_.path / "gone.persona.json").string());
    persona::writeFileAtomic(moved / "k.keyframes.json", text);
    const PreviewInputs in =
        readPreviewInputs(moved / "k.keyframes.json", {moved / "actor.persona.json"}, {}, {});
    QCOMPARE(in.personaFile, qs(moved / "actor.persona.json"));
    // Without it, the error names the keyframes file and the field.
    try {
      (void)readPreviewInputs(moved / "k.keyframes.json", {}, {}, {});
      QFAIL("no error for a missing Persona");
    } catch (const persona::Error& e) {
      QVERIFY2(QString(e.what()).contains("k.keyframes.json: persona.path"), e.what());
    }
  }

  void positionsAndSteps() {
    QVERIFY(preview_->loadNow(qs(fx_.keyframes)));
    const int n = preview_->frameCount();
    QSignalSpy moved(preview_.get(), &PreviewSession::positionChanged);
    preview_->setPosition(5);
    QCOMPARE(preview_->position(), 5);
    QCOMPARE(preview_->videoFrame(), preview_->inputs()->keyframes.frames[5].index);
    QCOMPARE(preview_->positionOfVideoFrame(preview_->videoFrame()), 5);
    QCOMPARE(preview_->positionOfVideoFrame(100000), -1);
    preview_->step(-10);
    QCOMPARE(preview_->position(), 0);
    preview_->step(n + 5);
    QCOMPARE(preview_->position(), n - 1);
    QCOMPARE(moved.count(), 3);
    preview_->setPosition(0);
    const int k = preview_->keyframeAfter();
    QVERIFY(k > 0 && preview_->inputs()->keyframes.frames[std::size_t(k)].keyframe());
    for (int i = 1; i < k; ++i)
      QVERIFY(!preview_->inputs()->keyframes.frames[std::size_t(i)].keyframe());
  }

  void paneContentAtAKeyframe() {
    QVERIFY(preview_->loadNow(qs(fx_.keyframes)));
    const auto& kf = preview_->inputs()->keyframes;
    const auto& lead = preview_->inputs()->plan.lead;
    QCOMPARE(kf.components[lead], std::string("mouth"));
    int pos = -1;
    for (std::size_t i = 0; i < kf.frames.size() && pos < 0; ++i)
      if (kf.frames[i].tracked && kf.frames[i].components[lead].matched()) pos = int(i);
    QVERIFY(pos >= 0);
    preview_->setPosition(pos);
    const auto* p = preview_->planFrame();
    const auto& c = kf.frames[std::size_t(pos)].components[lead];
    QCOMPARE(p->actorFrame, c.source.frame);
    QCOMPARE(p->actorClass, c.matchedClass);
    QVERIFY(!p->actorHeld);
    QCOMPARE(p->actorKeyframe, pos);
    const QStringList texts = preview_->componentTexts();
    QCOMPARE(texts.size(), static_cast<int>(kf.components.size()));
    QVERIFY2(texts[int(lead)].startsWith(QString::fromStdString("mouth: " + c.label + " ")),
             qPrintable(texts[int(lead)]));
    // The driver picks the avatar's mask: the Persona's or the user's own.
    const persona::Points3 byPersona = preview_->avatarMask();
    const persona::avatar::Vertices vp = preview_->avatarVertices();
    QSignalSpy driver(preview_.get(), &PreviewSession::driverChanged);
    preview_->setDriver(PreviewSession::Driver::UserMask);
    QCOMPARE(driver.count(), 1);
    const persona::Points3 byUser = preview_->avatarMask();
    QCOMPARE(byUser.size(), byPersona.size());
    double moved = 0;
    for (std::size_t v = 0; v < byUser.size(); ++v)
      moved = std::max(moved, (byUser[v] - byPersona[v]).norm());
    QVERIFY2(moved > 0.05, qPrintable(QString::number(moved)));
    QVERIFY((preview_->avatarVertices() - vp).cwiseAbs().maxCoeff() > 1e-3);
    // Playback's software rendering of the avatar: that size, not blank, changed by the driver.
    const persona::RgbImage byUserImage = preview_->avatarImage(200, 200);
    QCOMPARE(byUserImage.width, 200);
    QCOMPARE(byUserImage.height, 200);
    preview_->setDriver(PreviewSession::Driver::Persona);
    QVERIFY(preview_->avatarImage(200, 200).rgb != byUserImage.rgb);
    const auto [lo, hi] = std::minmax_element(byUserImage.rgb.begin(), byUserImage.rgb.end());
    QVERIFY(*hi - *lo > 100);
    preview_->setDriver(PreviewSession::Driver::UserMask);
    // The same masks as `persona preview` draws (planPreview).
    const auto plan = persona::avatar::planPreview(kf, preview_->inputs()->persona, 0, true);
    QCOMPARE(plan.frames[std::size_t(pos)].userFace.size(), byUser.size());
    for (std::size_t v = 0; v < byUser.size(); ++v)
      QVERIFY(plan.frames[std::size_t(pos)].userFace[v] == byUser[v]);
  }

  void playsAndPauses() {
    QVERIFY(preview_->loadNow(qs(fx_.keyframes)));
    QSignalSpy playing(preview_.get(), &PreviewSession::playingChanged);
    preview_->setPlaying(true);
    QVERIFY(preview_->playing());
    QTRY_VERIFY_WITH_TIMEOUT(preview_->position() >= 3, 10000);
    preview_->setPlaying(false);
    const int at = preview_->position();
    QTest::qWait(300);
    QCOMPARE(preview_->position(), at);
    // Played to the end, it stops at the last frame.
    preview_->setPosition(preview_->frameCount() - 3);
    preview_->setPlaying(true);
    QTRY_VERIFY_WITH_TIMEOUT(!preview_->playing(), 10000);
    QCOMPARE(preview_->position(), preview_->frameCount() - 1);
    QCOMPARE(playing.count(), 4);
  }

  void framesDecodeAheadAndBack() {
    VideoFrames frames(fx_.userVideo, 6, 2);
    QCOMPARE(frames.info().fps, 10.0);
    const persona::RgbImage f20 = persona::test::decodeVideoFrame(fx_.userVideo, 20),
                            f3 = persona::test::decodeVideoFrame(fx_.userVideo, 3);
    QVERIFY(!f20.empty() && !f3.empty());
    auto got = frames.wait(20, 10000);
    QVERIFY(got);
    QVERIFY(got->rgb == f20.rgb);
    // Decoded ahead of the request, within the window.
    QTRY_VERIFY_WITH_TIMEOUT(frames.get(26) != nullptr, 10000);
    QVERIFY(frames.get(27) == nullptr);
    QVERIFY(frames.get(10) == nullptr);  // behind the window
    // Back past the kept frames: decoded again from the start.
    got = frames.wait(3, 10000);
    QVERIFY(got);
    QVERIFY(got->rgb == f3.rgb);
    QVERIFY(frames.error().empty());
    // A fixed set of frames: exactly those.
    VideoFrames some(fx_.userVideo, std::set<int>{3, 20});
    QVERIFY(some.wait(20, 10000));
    QVERIFY(some.get(3)->rgb == f3.rgb);
    QVERIFY(some.get(4) == nullptr);
  }

  void loadWaitsForARunningJob() {
    std::atomic<bool> release{false};
    QVERIFY(review_->tasks()->start(
        "hold",
        [&release](const persona::Progress&) -> std::any {
          while (!release) std::this_thread::sleep_for(std::chrono::milliseconds(5));
          return {};
        },
        [](std::any) {}));
    QSignalSpy loaded(preview_.get(), &PreviewSession::loaded);
    QVERIFY(preview_->load(qs(fx_.keyframes)));
    QTest::qWait(150);
    QCOMPARE(loaded.count(), 0);
    release = true;
    QVERIFY(loaded.wait(20000));
    QVERIFY(preview_->isLoaded());
  }

  void exportCancelledKeepsTheFramesWritten() {
    QVERIFY(preview_->loadNow(qs(fx_.keyframes)));
    const fs::path out = tmp_.path / "cancelled";
    QSignalSpy exported(preview_.get(), &PreviewSession::exported);
    QSignalSpy cancelled(review_->tasks(), &TaskRunner::cancelled);
    persona::avatar::PreviewOptions o;
    QVERIFY(preview_->exportPreview(qs(out), o));
    QVERIFY(review_->tasks()->busy());
    review_->tasks()->cancel();
    // Cancelled before the first frame (writePreview throws Cancelled: the job is cancelled) or
    // after some (it returns the frames kept); the event loop runs all the while.
    QTRY_VERIFY_WITH_TIMEOUT(exported.count() + cancelled.count() == 1, 60000);
    const int frames = exported.isEmpty() ? 0 : exported.first().at(1).toInt();
    QVERIFY(frames < preview_->frameCount());
    int pngs = 0;
    if (fs::exists(out))
      for (const auto& e : fs::directory_iterator(out)) pngs += e.path().extension() == ".png";
    QCOMPARE(pngs, frames);
    QVERIFY(!review_->tasks()->busy());
  }

  void redrivePaths() {
    QCOMPARE(PreviewSession::redrivePath("/a/user.keyframes.json", 12),
             QString("/a/user.neutral-12.keyframes.json"));
    QCOMPARE(PreviewSession::redrivePath("/a/user.neutral-12.keyframes.json", 3),
             QString("/a/user.neutral-3.keyframes.json"));
    QCOMPARE(PreviewSession::redrivePath("/a/k.json", 0), QString("/a/k.neutral-0.keyframes.json"));
  }

  void newUserNeutralAsTheCli() {
    QVERIFY(preview_->loadNow(qs(fx_.keyframes)));
    const int neutral = 30;  // a frame of the surprise, not the first second
    QSignalSpy added(preview_.get(), &PreviewSession::keyframesAdded);
    QSignalSpy loaded(preview_.get(), &PreviewSession::loaded);
    QVERIFY(preview_->redriveWithNeutral(neutral));
    QVERIFY(added.wait(60000));
    QTRY_COMPARE_WITH_TIMEOUT(loaded.count(), 1, 10000);
    const QString out = PreviewSession::redrivePath(qs(fx_.keyframes), neutral);
    QCOMPARE(preview_->inputs()->keyframesFile, out);
    QVERIFY(preview_->keyframesFiles().contains(out));
    QCOMPARE(preview_->inputs()->keyframes.neutral.rule, std::string("frame"));
    QCOMPARE(preview_->inputs()->keyframes.neutral.frames, std::vector<int>{neutral});
    // The same bytes as the command line with the same inputs, the smoothing the keyframes
    // record included (the fixture's: 1, not drive's default).
    const int smooth = persona::readKeyframes(fx_.keyframes).smoothWindow;
    QCOMPARE(smooth, 1);
    const fs::path cli = tmp_.path / "cli.keyframes.json";
    const auto r = persona::test::runCli({"drive", "--model", q(fx_.model), "--persona",
                                          q(fx_.persona), "--track", q(fx_.userTrack), "--out",
                                          q(cli), "--neutral", QString::number(neutral), "--smooth",
                                          QString::number(smooth), "--quiet"});
    QVERIFY2(r.exitCode == 0, qPrintable(r.err));
    QVERIFY(persona::readTextFile(cli) == persona::readTextFile(out.toStdString()));
    // Another neutral changes the classification somewhere.
    const auto before = persona::readKeyframes(fx_.keyframes), after = persona::readKeyframes(cli);
    int changed = 0;
    for (std::size_t i = 0; i < before.frames.size(); ++i)
      for (std::size_t k = 0; k < before.frames[i].components.size(); ++k)
        changed += before.frames[i].components[k].label != after.frames[i].components[k].label;
    QVERIFY(changed > 0);
  }
};

QTEST_GUILESS_MAIN(TestStudioPreviewLogic)
#include "test_studio_preview_logic.moc"
