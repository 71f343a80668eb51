// Synthetic performances: determinism, a neutral first second, events that move what their
// AUs move and nothing else, the same person as in the scan database, paired frames of two
// subjects, script errors, the truth mask against preprocessing, and the video.
#include <QtTest>
#include <atomic>
#include <cmath>
#include <memory>
#include <set>

#include "persona/core/classes.h"
#include "persona/prep/preprocessor.h"
#include "persona/synth/generator.h"
#include "persona/synth/performance.h"
#include "persona/track/follow.h"
#include "support/test_support.h"

using namespace persona;
using persona::test::expectError;

namespace {
PerformanceEvent makeEvent(const std::string& cls, double onset, double apex, double offset,
                           double end) {
  PerformanceEvent e;
  e.className = cls;
  e.onset = onset;
  e.apex = apex;
  e.offset = offset;
  e.end = end;
  return e;
}
// 1 s neutral, a smile (apex 1.4–2.2 s), an outer brow raise (apex 3.0–3.6 s), 1 s rest.
PerformanceScript shortScript() {
  PerformanceScript s;
  s.fps = 25;
  s.events = {makeEvent("LFAU_12", 1.0, 1.4, 2.2, 2.5), makeEvent("UFAU_2", 2.6, 3.0, 3.6, 3.9)};
  return s;
}
PerformanceOptions subject(int n, std::uint64_t seed = 11) {
  PerformanceOptions o;
  o.subject = n;
  o.seed = seed;
  return o;
}
double maxMove(const Points2& a, const Points2& b, int first, int last) {
  double m = 0;
  for (int i = first; i <= last; ++i) m = std::max(m, (a[i] - b[i]).norm());
  return m;
}
double meanDistance(const Points3& a, const Points3& b) {
  double d = 0;
  for (std::size_t i = 0; i < a.size(); ++i) d += (a[i] - b[i]).norm();
  return d / static_cast<double>(a.size());
}
int frameAt(const PerformanceScript& s, double t) {
  return static_cast<int>(std::lround(t * s.fps));
}
}  // namespace

class TestSynthPerformance : public QObject {
  Q_OBJECT
 private slots:
  void sameOptionsSameBytes_otherTakeOtherNoise() {
    const SyntheticPerformer a(shortScript(), subject(2)), b(shortScript(), subject(2));
    auto take = subject(2);
    take.take = 1;
    const SyntheticPerformer c(shortScript(), take);
    const auto fa = performFrames(a, 2), fb = performFrames(b, 1), fc = performFrames(c, 2);
    QCOMPARE(fa.size(), std::size_t(shortScript().frameCount()));
    QCOMPARE(serializePerformanceTruth(a, fa), serializePerformanceTruth(b, fb));
    QCOMPARE(serializeTrack(performanceTrack(a, fa, "")),
             serializeTrack(performanceTrack(b, fb, "")));
    QVERIFY(serializeTrack(performanceTrack(a, fa, "")) !=
            serializeTrack(performanceTrack(c, fc, "")));
  }

  void firstSecondIsNeutral() {
    const PerformanceScript s = shortScript();
    const SyntheticPerformer p(s, subject(4));
    const PerformanceFrame rest = p.neutral();
    double sum = 0;
    int n = 0;
    for (int i = 0; i <= frameAt(s, 1.0); ++i) {
      const PerformanceFrame f = p.frame(i);
      QCOMPARE(QString::fromStdString(f.className), QString("N"));
      QVERIFY(f.active.empty() && f.actions.empty());
      QVERIFY2(maxMove(f.truthImage, rest.truthImage, 0, 67) < 1e-9,
               qPrintable(QString::number(i)));
      QVERIFY(meanDistance(f.mask, rest.mask) < 1e-9);
      for (int k = 0; k < ibug::kCount; ++k, n += 2)
        sum += (f.points[k] - rest.truthImage[k]).squaredNorm();
    }
    // The reported points are the neutral plus tracker noise of --pts-noise (1 px) per axis.
    const double rms = std::sqrt(sum / n);
    QVERIFY2(rms > 0.8 && rms < 1.2, qPrintable(QString::number(rms)));
    // The first frame after the neutral second is no longer at rest.
    QVERIFY(!p.frame(frameAt(s, 1.0) + 1).active.empty());
  }

  void mouthApexMovesTheMouthOnly() {
    PerformanceScript s;
    s.events = {makeEvent("LFAU_12", 1.0, 1.4, 2.2, 2.6)};
    auto o = subject(5);
    o.leakage = false;
    o.ptsNoise = 0;
    const SyntheticPerformer p(s, o);
    const PerformanceFrame rest = p.neutral(), apex = p.frame(frameAt(s, 1.8));
    QCOMPARE(QString::fromStdString(apex.className), QString("LFAU_12"));
    QCOMPARE(apex.active.size(), std::size_t(1));
    QCOMPARE(QString::fromStdString(apex.active[0].phase), QString("apex"));
    QCOMPARE(apex.active[0].weight, 1.0);
    QCOMPARE(apex.actions.size(), std::size_t(2));  // AU12 on both sides, nothing else
    QVERIFY(apex.actions.count("AU12L") && apex.actions.count("AU12R"));
    const double mouth = maxMove(apex.truthImage, rest.truthImage, 48, 67);
    const double upper = std::max(maxMove(apex.truthImage, rest.truthImage, 17, 29),
                                  maxMove(apex.truthImage, rest.truthImage, 36, 47));
    qInfo("LFAU_12 apex: mouth points move up to %.2f px, brows/eyes/nose bridge %.4f px", mouth,
          upper);
    QVERIFY2(mouth > 5.0, qPrintable(QString::number(mouth)));
    QVERIFY2(upper < 0.1, qPrintable(QString::number(upper)));
    // The corners go up and out (image y points down).
    QVERIFY(apex.truthImage[48].y() < rest.truthImage[48].y() - 3 &&
            apex.truthImage[54].y() < rest.truthImage[54].y() - 3);
    QVERIFY(apex.truthImage[54].x() - apex.truthImage[48].x() >
            rest.truthImage[54].x() - rest.truthImage[48].x() + 3);
    // In the mask the mouth moves, the brows and eyes hardly (the K0 fit on the stable
    // points, 51 among them, shifts them a little).
    double mouthMask = 0, upperMask = 0;
    for (int i = 48; i <= 67; ++i)
      mouthMask = std::max(mouthMask, (apex.mask[i] - rest.mask[i]).norm());
    for (int i = 17; i <= 47; ++i)
      if (i < 27 || i > 35) upperMask = std::max(upperMask, (apex.mask[i] - rest.mask[i]).norm());
    qInfo("LFAU_12 apex mask: mouth up to %.2f mm, brows/eyes up to %.2f mm", mouthMask, upperMask);
    QVERIFY(mouthMask > 2.0);
    QVERIFY(upperMask < 0.3 * mouthMask);
    // Onset and offset are smooth: half-way up the weight is between 0 and 1 and rising.
    const PerformanceFrame rising = p.frame(frameAt(s, 1.2));
    QCOMPARE(QString::fromStdString(rising.active.at(0).phase), QString("onset"));
    QVERIFY(rising.active[0].weight > 0.2 && rising.active[0].weight < 0.8);
    QVERIFY(p.frame(frameAt(s, 2.4)).active.at(0).phase == "offset");
    QVERIFY(p.frame(frameAt(s, 2.7)).active.empty());
  }

  void explicitActionUnitsOnOneSide() {
    PerformanceScript s;
    PerformanceEvent e = makeEvent("", 1.0, 1.3, 1.9, 2.2);
    e.actionUnits = {{"AU12L", 1.0}};
    s.events = {e};
    auto o = subject(1);
    o.leakage = false;
    const SyntheticPerformer p(s, o);
    const PerformanceFrame rest = p.neutral(), apex = p.frame(frameAt(s, 1.6));
    QCOMPARE(QString::fromStdString(apex.active.at(0).label), QString("AU12L"));
    QCOMPARE(apex.actions.size(), std::size_t(1));
    QVERIFY(apex.actions.count("AU12L"));
    // 54 is the subject's left mouth corner.
    QVERIFY((apex.truthImage[54] - rest.truthImage[54]).norm() >
            4 * (apex.truthImage[48] - rest.truthImage[48]).norm());
  }

  void samePersonAsInTheDatabase() {
    SynthOptions so;
    so.seed = 11;
    so.subjects = 8;
    so.ptsNoise = 0;
    auto neutralScan = [&](int n) {
      ScanId id = ScanId::parse("bs000_N_N_0");
      id.subject = n;
      return generateScan(so, id);
    };
    const SyntheticScan scan6 = neutralScan(6), scan7 = neutralScan(7);
    const PerformanceFrame rest = SyntheticPerformer(shortScript(), subject(6)).neutral();
    const double same = meanDistance(rest.landmarks, scan6.truthLandmarks);
    const double other = meanDistance(rest.landmarks, scan7.truthLandmarks);
    qInfo("neutral landmarks vs the database's N scan: same subject %.3f mm, another %.3f mm", same,
          other);
    QVERIFY2(same < 0.8, qPrintable(QString::number(same)));  // the N scan has a little leakage
    QVERIFY(other > 2 * same);

    // The truth mask is the mask preprocessing builds from that subject's scan.
    ScanInputs in;
    in.id = scan6.id;
    in.grid = scan6.grid;
    in.lm2 = scan6.lm2;
    in.lm3 = scan6.lm3.points;
    in.pts = scan6.pts;
    in.imageWidth = scan6.image.width;
    in.imageHeight = scan6.image.height;
    const ScanResult r = Preprocessor().run(in);
    const double maskError = meanDistance(rest.mask, r.maskRegistered);
    Points3 derivedTruth(rest.mask.begin() + ibug::kCount, rest.mask.end()),
        derivedPrep(r.maskRegistered.begin() + ibug::kCount, r.maskRegistered.end());
    const double derivedError = meanDistance(derivedTruth, derivedPrep);
    qInfo(
        "truth mask vs prep's mask of the N scan: %.3f mm (derived vertices %.3f mm), K0 fit %.3f "
        "mm",
        maskError, derivedError, rest.maskRms);
    QVERIFY2(maskError < 1.0 && derivedError < 1.0, qPrintable(QString::number(derivedError)));
    QCOMPARE(rest.mask.size(), std::size_t(MaskTopology::standard().vertexCount()));
  }

  void twoSubjectsPairedFramesDifferentStyle() {
    const PerformanceScript s = shortScript();
    auto oa = subject(3), ob = subject(8);
    const SyntheticPerformer a(s, oa), b(s, ob);
    const auto fa = performFrames(a), fb = performFrames(b);
    QCOMPARE(fa.size(), fb.size());
    for (std::size_t i = 0; i < fa.size(); ++i) {
      QCOMPARE(fa[i].index, fb[i].index);
      QCOMPARE(fa[i].time, fb[i].time);
      QCOMPARE(fa[i].className, fb[i].className);
      QCOMPARE(fa[i].active.size(), fb[i].active.size());
      for (std::size_t k = 0; k < fa[i].active.size(); ++k) {
        QCOMPARE(fa[i].active[k].event, fb[i].active[k].event);
        QCOMPARE(fa[i].active[k].weight, fb[i].active[k].weight);
      }
    }
    // The same script position, performed each in its own way: the displacements from each
    // subject's own neutral differ.
    const PerformanceFrame ra = a.neutral(), rb = b.neutral();
    for (double t : {1.8, 3.3}) {
      const int i = frameAt(s, t);
      double moveA = 0, moveB = 0, styleGap = 0;
      for (std::size_t v = 0; v < ra.mask.size(); ++v) {
        const Point3 da = fa[i].mask[v] - ra.mask[v], db = fb[i].mask[v] - rb.mask[v];
        moveA = std::max(moveA, da.norm());
        moveB = std::max(moveB, db.norm());
        styleGap = std::max(styleGap, (da - db).norm());
      }
      qInfo("t = %.1f s (%s): largest move %.2f / %.2f mm, largest difference of the moves %.2f mm",
            t, fa[i].className.c_str(), moveA, moveB, styleGap);
      QVERIFY(moveA > 1.5 && moveB > 1.5);
      QVERIFY(styleGap > 0.5);
    }
    QVERIFY(meanDistance(ra.mask, rb.mask) > 0.5);  // and they are two people
  }

  void defaultScriptCoversTheClassTable() {
    const PerformanceScript s = defaultPerformanceScript();
    std::set<std::string> classes;
    for (const auto& e : s.events) {
      classes.insert(e.className);
      QVERIFY(e.onset >= PerformanceScript::kNeutralLead);
    }
    for (const auto& c : expressionClasses())
      QCOMPARE(classes.count(c.name),
               c.category == Category::Neutral ? std::size_t(0) : std::size_t(1));
    QVERIFY(s.fps >= 25 && s.fps <= 30);
    QCOMPARE(s.frameCount(), static_cast<int>(std::lround(s.length() * s.fps)));
    // The file form reads back to the same script.
    const std::string text = serializePerformanceScript(s);
    QCOMPARE(serializePerformanceScript(parsePerformanceScript(text, "default.json")), text);
  }

  void scriptErrorsNameFileAndField_data() {
    QTest::addColumn<QString>("text");
    QTest::addColumn<QString>("field");
    QTest::addColumn<QString>("message");
    const QString times = R"("onset": 1.2, "apex": 1.5, "offset": 2, "end": 2.5)";
    QTest::newRow("not json") << "{\"events\": ["
                              << "s.json"
                              << "not valid JSON";
    QTest::newRow("no events") << R"({"events": []})"
                               << "events"
                               << "no events";
    QTest::newRow("events not a list") << R"({"events": 3})"
                                       << "events"
                                       << "not a list";
    QTest::newRow("neutral second")
        << R"({"events": [{"class": "LFAU_12", "onset": 0.5, "apex": 1, "offset": 2, "end": 3}]})"
        << "events[0].onset"
        << "first second";
    QTest::newRow("unknown class") << R"({"events": [{"class": "LFAU_99", )" + times + "}]}"
                                   << "events[0].class"
                                   << "not a class of the class table";
    QTest::newRow("neutral class") << R"({"events": [{"class": "N", )" + times + "}]}"
                                   << "events[0].class"
                                   << "performs no action units";
    QTest::newRow("unknown AU") << R"({"events": [{"aus": {"AU99": 1}, )" + times + "}]}"
                                << "events[0].aus.AU99"
                                << "not an action unit";
    QTest::newRow("AU intensity") << R"({"events": [{"aus": {"AU12L": -1}, )" + times + "}]}"
                                  << "events[0].aus.AU12L"
                                  << "intensity";
    QTest::newRow("nothing to do") << "{\"events\": [{" + times + "}]}"
                                   << "events[0]"
                                   << "needs a";
    QTest::newRow("apex before onset")
        << R"({"events": [{"class": "UFAU_1", "onset": 2, "apex": 1.5, "offset": 2.5, "end": 3}]})"
        << "events[0].apex"
        << "after the onset";
    QTest::newRow("missing end")
        << R"({"events": [{"class": "UFAU_1", "onset": 2, "apex": 2.5, "offset": 3}]})"
        << "events[0].end"
        << "missing";
    QTest::newRow("typo") << R"({"events": [{"class": "UFAU_1", "ofset": 3, )" + times + "}]}"
                          << "events[0].ofset"
                          << "unknown field";
    QTest::newRow("time not a number")
        << R"({"events": [{"class": "UFAU_1", "onset": "2", "apex": 2.5, "offset": 3, "end": 4}]})"
        << "events[0].onset"
        << "not a number";
    QTest::newRow("newer version") << R"({"version": 2, "events": []})"
                                   << "version"
                                   << "newer version";
    QTest::newRow("other format") << R"({"format": "persona-track", "events": []})"
                                  << "format"
                                  << "expected";
    QTest::newRow("short duration")
        << R"({"duration": 2, "events": [{"class": "UFAU_1", )" + times + "}]}"
        << "duration"
        << "before the last event";
    QTest::newRow("fps") << R"({"fps": 0, "events": [{"class": "UFAU_1", )" + times + "}]}"
                         << "fps"
                         << "1..120";
  }
  void scriptErrorsNameFileAndField() {
    QFETCH(QString, text);
    QFETCH(QString, field);
    QFETCH(QString, message);
    expectError([&] { parsePerformanceScript(text.toStdString(), "s.json"); },
                "s.json: " + (field == "s.json" ? QString() : field + ": "), message);
  }

  void badOptions() {
    auto o = subject(0);
    o.subject = -1;
    expectError([&] { SyntheticPerformer(shortScript(), o); }, "--subject");
    o = subject(0);
    o.headMotion = 45;
    expectError([&] { SyntheticPerformer(shortScript(), o); }, "--head-motion");
    expectError([&] { SyntheticPerformer(shortScript(), subject(0)).frame(1000); },
                "outside the performance");
  }

  void headMotionMovesThePointsNotTheMask() {
    auto still = subject(2), moving = subject(2);
    moving.headMotion = 3.0;
    still.ptsNoise = moving.ptsNoise = 0;
    const SyntheticPerformer a(shortScript(), still), b(shortScript(), moving);
    const int i = frameAt(shortScript(), 3.3);
    const PerformanceFrame fa = a.frame(i), fb = b.frame(i);
    QVERIFY(fb.head.norm() > 0.1);
    QVERIFY(maxMove(fa.truthImage, fb.truthImage, 0, 67) > 0.5);
    QVERIFY(meanDistance(fa.mask, fb.mask) < 1e-9);  // the truth mask is in the head frame
  }

  void videoHasEveryFrameAtTheRightSize() {
    PerformanceScript s;
    s.events = {makeEvent("LFAU_27", 1.0, 1.2, 1.5, 1.7)};
    s.duration = 2.0;
    auto o = subject(3);
    o.imageWidth = 320;
    o.imageHeight = 400;
    const SyntheticPerformer p(s, o);
    QVERIFY(p.image(0).rgb == p.image(10).rgb);  // the neutral second: the same picture
    QVERIFY(p.image(0).rgb != p.image(frameAt(s, 1.3)).rgb);
    QTemporaryDir dir;
    const std::filesystem::path file = dir.filePath("perf.avi").toStdString();
    const PerformanceVideo v = writePerformanceVideo(file, p, 2);
    QCOMPARE(v.frames, p.frameCount());
    QVERIFY(!v.cancelled);
    QCOMPARE(QDir(dir.path()).entryList(QDir::Files | QDir::Hidden).size(),
             1);  // no temporary left
    auto reader = openVideo(file);
    QCOMPARE(reader->info().width, 320);
    QCOMPARE(reader->info().height, 400);
    QCOMPARE(reader->info().frameCount, p.frameCount());
    RgbImage frame;
    int decoded = 0;
    double diff = 0;
    const RgbImage first = p.image(0);
    while (reader->read(frame)) {
      if (decoded == 0)
        for (std::size_t k = 0; k < frame.rgb.size(); ++k)
          diff += std::abs(int(frame.rgb[k]) - int(first.rgb[k]));
      ++decoded;
    }
    QCOMPARE(decoded, p.frameCount());
    diff /= static_cast<double>(first.rgb.size());
    QVERIFY2(diff < 4.0,
             qPrintable(QString("mean JPEG error %1").arg(diff)));  // the picture, not another
  }

  void cancelledVideoKeepsTheFramesRendered() {
    PerformanceScript s;
    s.events = {makeEvent("UFAU_1", 1.0, 1.2, 1.5, 1.7)};
    const SyntheticPerformer p(s, subject(0));
    auto cancel = std::make_shared<std::atomic<bool>>(false);
    const Progress progress([cancel](double, const std::string&) { cancel->store(true); }, cancel);
    QTemporaryDir dir;
    const std::filesystem::path file = dir.filePath("cut.avi").toStdString();
    const PerformanceVideo v =
        writePerformanceVideo(file, p, 1, progress);  // cancelled after one batch
    QVERIFY(v.cancelled);
    QVERIFY(v.frames > 0 && v.frames < p.frameCount());
    auto reader = openVideo(file);
    RgbImage frame;
    int decoded = 0;
    while (reader->read(frame)) ++decoded;
    QCOMPARE(decoded, v.frames);
  }
};

QTEST_APPLESS_MAIN(TestSynthPerformance)
#include "test_synth_performance.moc"
