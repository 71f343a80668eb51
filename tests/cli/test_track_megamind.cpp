// Tracking a real clip: Debian's opencv-doc Megamind.avi (270 frames, two animated
// characters in alternating close-ups). Tracking by identity while following must give one
// track per character, with landmarks wherever that character's face is in close-up and
// points inside an independent detection of the face. The reference is the same plugin
// with detection (and identification) on every frame. Writes overlay frames for a person
// to look at: build/tests/megamind_overlay/frame_*.png.
#include <QDir>
#include <QFile>
#include <QtTest>
#include <map>
#include <set>

#include "persona/track/track.h"
#include "support/test_support.h"

using namespace persona;

namespace {
const QString kVideo = "/usr/share/doc/opencv-doc/examples/data/Megamind.avi";

// The persona tool's exit code; its stderr into 'err' when given.
int runTool(const QStringList& args, QByteArray* err = nullptr) {
  const persona::test::CliResult r = persona::test::runCli(args);
  if (err) *err = r.err.toUtf8();
  return r.exitCode;
}

std::map<int, const TrackFrame*> successes(const FaceTrack& f) {
  std::map<int, const TrackFrame*> out;
  for (const auto& fr : f.frames)
    if (fr.success) out[fr.index] = &fr;
  return out;
}
}  // namespace

class TestTrackMegamind : public QObject {
  Q_OBJECT
  QString dir_;
  Track follow_, reference_;

 private slots:
  void initTestCase() {
    if (!QFile::exists(kVideo)) QSKIP("Megamind.avi not installed (Debian package opencv-doc)");
    dir_ = QString(PERSONA_BINARY_DIR) + "/tests/megamind";
    QDir().mkpath(dir_);
    QByteArray err;
    QVERIFY2(runTool({"track", kVideo, "--face", "identity", "--out", dir_ + "/follow.json", "-q"},
                     &err) == 0,
             err.constData());
    QVERIFY2(runTool({"track", kVideo, "--face", "identity", "--every", "1", "--out",
                      dir_ + "/reference.json", "-q"},
                     &err) == 0,
             err.constData());
    follow_ = readTrack((dir_ + "/follow.json").toStdString());
    reference_ = readTrack((dir_ + "/reference.json").toStdString());
  }

  void twoPersonsWithLandmarksInMostFrames() {
    QCOMPARE(follow_.video.frameCount, 270);
    QCOMPARE(follow_.video.width, 720);
    QCOMPARE(follow_.faces.size(), std::size_t(2));
    QCOMPARE(reference_.faces.size(), std::size_t(2));
    for (const auto& f : follow_.faces) {
      QCOMPARE(f.frames.size(), std::size_t(270));
      // Each character holds the screen for roughly half of the clip.
      QVERIFY2(f.successCount() >= 90, qPrintable(QString::number(f.successCount())));
    }
    int detected = 0, followed = 0;
    for (const auto& f : follow_.faces)
      for (const auto& fr : f.frames) {
        detected += fr.success && fr.source == FrameSource::Detected;
        followed += fr.success && fr.source == FrameSource::Followed;
      }
    QVERIFY2(followed > 3 * detected, "most frames should need only the landmark net");
  }

  void eachPersonFollowedWhereverInCloseUp() {
    std::set<const FaceTrack*> used;
    for (const auto& ref : reference_.faces) {
      const auto rs = successes(ref);
      // The followed person that shares most frames with this reference person.
      const FaceTrack* best = nullptr;
      std::size_t bestShared = 0;
      for (const auto& f : follow_.faces) {
        std::size_t shared = 0;
        for (const auto& [i, fr] : successes(f)) shared += rs.count(i);
        if (shared > bestShared) {
          bestShared = shared;
          best = &f;
        }
      }
      QVERIFY(best);
      QVERIFY2(used.insert(best).second, "both reference persons map to one followed person");
      const auto fs = successes(*best);
      int closeUps = 0, tracked = 0, common = 0, inside = 0;
      for (const auto& [i, r] : rs) {
        if (r->box->height < 0.25 * reference_.video.height) continue;
        ++closeUps;
        if (!fs.count(i)) continue;
        ++tracked;
        // Points of the followed track inside the box the detector found on this frame.
        const Box box = r->box->scaled(1.2);
        int in = 0;
        for (const auto& p : fs.at(i)->points) in += box.contains(p);
        ++common;
        inside += in >= 0.9 * ibug::kCount;
      }
      int invented = 0;
      for (const auto& [i, f] : fs) invented += !rs.count(i);
      const QString what = QString(
                               "%1: %2 close-up frames, %3 tracked, %4/%5 inside the detected box, "
                               "%6 frames without a reference detection")
                               .arg(QString::fromStdString(ref.label))
                               .arg(closeUps)
                               .arg(tracked)
                               .arg(inside)
                               .arg(common)
                               .arg(invented);
      qInfo("%s", qPrintable(what));
      QVERIFY2(closeUps >= 80, qPrintable(what));
      QVERIFY2(tracked >= 0.85 * closeUps, qPrintable(what));
      QVERIFY2(inside >= 0.95 * common, qPrintable(what));
      QVERIFY2(invented <= 0.1 * static_cast<double>(fs.size()), qPrintable(what));
    }
  }

  void overlayFramesForAPersonToLookAt() {
    const QString out = QString(PERSONA_BINARY_DIR) + "/tests/megamind_overlay";
    QDir(out).removeRecursively();
    QByteArray err;
    QVERIFY2(runTool({"overlay", dir_ + "/follow.json", "--out", out, "--frames", "60", "--frames",
                      "120", "--frames", "155", "--frames", "210", "-q"},
                     &err) == 0,
             err.constData());
    for (const char* f :
         {"frame_000060.png", "frame_000120.png", "frame_000155.png", "frame_000210.png"})
      QVERIFY2(QFile(out + "/" + f).size() > 10000, f);
    qInfo("overlay frames in %s", qPrintable(out));
  }
};

QTEST_GUILESS_MAIN(TestTrackMegamind)
#include "test_track_megamind.moc"
