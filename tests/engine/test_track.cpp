// The track layer: file format, importers on hand-made files, smoothing, statistics, and
// the tracker plugin protocol's failure handling with fake plugins.
#include <QTemporaryDir>
#include <QtTest>
#include <cmath>
#include <filesystem>
#include <functional>
#include <optional>

#include "../support/fake_plugin.h"
#include "persona/core/error.h"
#include "persona/core/files.h"
#include "persona/core/random.h"
#include "persona/track/filter.h"
#include "persona/track/follow.h"
#include "persona/track/importers.h"
#include "persona/track/overlay.h"
#include "persona/track/plugin.h"
#include "persona/track/track.h"

using namespace persona;
namespace fs = std::filesystem;

namespace {
const fs::path kData = fs::path(PERSONA_TEST_DATA) / "track";

Points2 line68(double x0, double y0, double dx, double dy) {
  Points2 p;
  for (int i = 0; i < 68; ++i)
    p.emplace_back(x0 + dx * i + 3 * std::sin(i), y0 + dy * i + 2 * std::cos(i));
  return p;
}

Track sampleTrack() {
  Track t;
  t.tracker = "test";
  t.video = {"/videos/a.avi", 25.0, 640, 480, 3};
  FaceTrack f;
  f.id = 4;
  f.label = "person 1";
  for (int i = 0; i < 3; ++i) {
    TrackFrame fr;
    fr.index = i;
    fr.time = i / 25.0;
    fr.success = i != 1;
    fr.confidence = fr.success ? 0.75 : 0.0;
    fr.source = i == 0 ? FrameSource::Detected : FrameSource::Followed;
    if (fr.success) {
      fr.points = line68(100.125 + i, 50.5, 1.5, 0.25);
      fr.pointConfidence.assign(68, 0.5);
      fr.pose = HeadPose{{0.1, -0.2, 0.3}, Eigen::Vector3d(10, 20, 400), "openface"};
      fr.box = Box{90, 40, 120, 130};
    }
    f.frames.push_back(fr);
  }
  t.faces.push_back(f);
  return t;
}

QString message(const std::function<void()>& fn) {
  try {
    fn();
  } catch (const std::exception& e) {
    return QString::fromStdString(e.what());
  }
  return {};
}

// The size of the test videos' frames.
constexpr int kFrameWidth = 400, kFrameHeight = 300;
constexpr std::size_t kGreyFrameBytes = std::size_t(kFrameWidth) * kFrameHeight * 3;

// Test frames, each pixel's grey value painted by a function of the frame index and x.
class PaintedFrames : public FrameReader {
 public:
  PaintedFrames(std::string name, int count, std::function<std::uint8_t(int, int)> paint)
      : name_(std::move(name)), count_(count), paint_(std::move(paint)) {}
  VideoInfo info() const override { return {name_, 25.0, kFrameWidth, kFrameHeight, count_}; }
  bool read(RgbImage& f) override {
    if (next_ >= count_) return false;
    f.width = kFrameWidth;
    f.height = kFrameHeight;
    f.rgb.resize(kGreyFrameBytes);
    for (int x = 0; x < kFrameWidth; ++x) {
      const std::uint8_t v = paint_(next_, x);
      for (int y = 0; y < kFrameHeight; ++y) std::fill_n(f.pixel(x, y), 3, v);
    }
    ++next_;
    return true;
  }

 private:
  std::string name_;
  int count_;
  std::function<std::uint8_t(int, int)> paint_;
  int next_ = 0;
};

// Solid grey frames; a video stand-in for the tracking loop.
struct GreyFrames : PaintedFrames {
  explicit GreyFrames(int count) : PaintedFrames("grey", count, [](int, int) { return 100; }) {}
};

// Grey frames, dark before frame 'cut' and bright from it: a scene cut there.
struct CutFrames : PaintedFrames {
  CutFrames(int count, int cut)
      : PaintedFrames("cut", count, [cut](int i, int) { return i < cut ? 30 : 200; }) {}
};

// Frames that darken from left to right, so that a tracker can tell a mirrored frame.
struct GradientFrames : PaintedFrames {
  explicit GradientFrames(int count)
      : PaintedFrames("gradient", count, [](int, int x) {
          return static_cast<std::uint8_t>(255 - x * 255 / kFrameWidth);
        }) {}
};

// An in-process tracker over scripted faces: each is present in frames [from, to] with its
// box a function of the frame. detect() lists the faces present (and, where a face has
// 'detectable', only in the frames it accepts: a detector that misses it); landmarks()
// answers for a crop the face it overlaps most (none when that covers less than half of the
// face), as a landmark net sees the face in its crop.
class ScriptedFaces : public LandmarkTracker {
 public:
  struct Face {
    int from, to;
    std::function<Box(int)> box;
    std::function<bool(int)> detectable = {};
    // Like a real detector, the face is missed when it fills more than this fraction of the
    // image's width (a close-up); 0: found at any size.
    double maxFill = 0.0;
  };
  explicit ScriptedFaces(std::vector<Face> faces) : faces_(std::move(faces)) {}
  // Descriptors per face (in the faces' order), and the tracker's identity threshold.
  ScriptedFaces(std::vector<Face> faces, std::vector<std::vector<float>> descriptors,
                double identityThreshold)
      : faces_(std::move(faces)),
        descriptors_(std::move(descriptors)),
        identityThreshold_(identityThreshold) {}
  std::string name() const override { return "scripted"; }
  bool hasDescriptors() const override { return !descriptors_.empty(); }
  double identityThreshold() const override { return identityThreshold_; }
  // Boxes are scripted in the frames' pixels (kFrameWidth x kFrameHeight); an image larger
  // than that is the frame inside a border (TrackOptions::detectPad), answered in its pixels.
  std::vector<DetectedFace> detect(int frame, const RgbImage& image, bool descriptors) override {
    std::vector<DetectedFace> out;
    const double dx = (image.width - kFrameWidth) / 2.0, dy = (image.height - kFrameHeight) / 2.0;
    for (std::size_t k = 0; k < faces_.size(); ++k) {
      const Face& f = faces_[k];
      if (frame >= f.from && frame <= f.to && (!f.detectable || f.detectable(frame)) &&
          (f.maxFill <= 0 || f.box(frame).width <= f.maxFill * image.width)) {
        DetectedFace d;
        d.box = f.box(frame);
        d.box.x += dx;
        d.box.y += dy;
        d.score = 0.9;
        d.points = shape(d.box);
        if (descriptors && k < descriptors_.size()) d.descriptor = descriptors_[k];
        out.push_back(d);
      }
    }
    return out;
  }
  std::vector<FaceLandmarks> landmarks(int frame, const RgbImage&,
                                       const std::vector<Box>& boxes) override {
    std::vector<FaceLandmarks> out;
    for (const Box& c : boxes) {
      FaceLandmarks lm;
      double best = 0;
      for (const auto& f : faces_) {
        if (frame < f.from || frame > f.to) continue;
        const Box b = f.box(frame);
        const double w = std::min(b.x + b.width, c.x + c.width) - std::max(b.x, c.x);
        const double h = std::min(b.y + b.height, c.y + c.height) - std::max(b.y, c.y);
        const double overlap = w > 0 && h > 0 ? w * h : 0;
        if (overlap > best && overlap >= 0.5 * b.area()) {
          best = overlap;
          lm.points = shape(b);
        }
      }
      out.push_back(lm);
    }
    return out;
  }
  // The same face-like ring of 68 points as the fake plugin, spanning 0.8 of the box.
  static Points2 shape(const Box& b) {
    Points2 p;
    for (int i = 0; i < 68; ++i) {
      const double a = 2 * M_PI * i / 68, r = 0.5 - 0.15 * (i % 3) / 2.0;
      p.emplace_back(b.x + b.width * (0.5 + 0.8 * r * std::cos(a)),
                     b.y + b.height * (0.5 + 0.8 * r * std::sin(a)));
    }
    return p;
  }

 private:
  std::vector<Face> faces_;
  std::vector<std::vector<float>> descriptors_;
  double identityThreshold_ = kDefaultIdentityThreshold;
};

// Opens GreyFrames anew each time and counts the openings.
struct GreyOpener {
  int frames;
  std::shared_ptr<int> opened = std::make_shared<int>(0);
  std::unique_ptr<FrameReader> operator()() const {
    ++*opened;
    return std::make_unique<GreyFrames>(frames);
  }
};

// The followed face's box centre in each frame, or none.
std::optional<Point2> centreAt(const FaceTrack& f, int frame) {
  const TrackFrame& fr = f.frames[static_cast<std::size_t>(frame)];
  if (!fr.success) return std::nullopt;
  return Box::around(fr.points).center();
}
}  // namespace

class TestTrack : public QObject {
  Q_OBJECT
 private slots:
  // ------------------------------------------------------------ file format
  void roundTripKeepsEverything() {
    const Track t = sampleTrack();
    const Track r = parseTrack(serializeTrack(t), "mem.json");
    QCOMPARE(r.tracker, std::string("test"));
    QCOMPARE(r.video.path, t.video.path);
    QCOMPARE(r.video.frameCount, 3);
    QCOMPARE(r.faces.size(), std::size_t(1));
    QCOMPARE(r.faces[0].id, 4);
    QCOMPARE(r.faces[0].frames.size(), std::size_t(3));
    const TrackFrame& a = t.faces[0].frames[2];
    const TrackFrame& b = r.faces[0].frames[2];
    QVERIFY(b.source == FrameSource::Followed);
    QVERIFY(b.success && !r.faces[0].frames[1].success);
    QVERIFY(r.faces[0].frames[1].points.empty());
    for (int i = 0; i < 68; ++i) QVERIFY((a.points[i] - b.points[i]).norm() < 1e-3);
    QVERIFY(b.pose && b.pose->translation && std::abs(b.pose->translation->z() - 400) < 1e-9);
    QCOMPARE(b.pose->source, std::string("openface"));
    QVERIFY(b.box && std::abs(b.box->height - 130) < 1e-9);
    QCOMPARE(b.pointConfidence.size(), std::size_t(68));
  }

  void newerVersionAndCorruptFilesFailNamingTheFile() {
    std::string text = serializeTrack(sampleTrack());
    const auto at = text.find("\"version\":1");
    QVERIFY(at != std::string::npos);
    std::string newer = text;
    newer.replace(at, 11, "\"version\":7");
    bool version = false;
    try {
      parseTrack(newer, "clip.track.json");
    } catch (const VersionError& e) {
      version = true;
      QVERIFY(QString(e.what()).contains("clip.track.json"));
      QVERIFY(QString(e.what()).contains("newer"));
    }
    QVERIFY(version);
    QVERIFY(message([&] {
              parseTrack(text.substr(0, text.size() / 2), "cut.json");
            }).contains("cut.json"));
    std::string wrong = text;
    const auto p = wrong.find("\"points\":[");
    wrong.insert(p + 10, "1,2,");  // 69 points
    const QString m = message([&] { parseTrack(wrong, "w.json"); });
    QVERIFY2(m.contains("w.json") && m.contains("68"), qPrintable(m));
  }

  void writeIsAtomicAndReadsBack() {
    QTemporaryDir dir;
    const fs::path file = fs::path(dir.path().toStdString()) / "sub" / "t.json";
    writeTrack(file, sampleTrack());
    QCOMPARE(readTrack(file).faces[0].frames.size(), std::size_t(3));
    int entries = 0;
    for (const auto& e : fs::directory_iterator(file.parent_path())) entries += e.is_regular_file();
    QCOMPARE(entries, 1);  // no temporary left behind
    Track bad = sampleTrack();
    bad.faces[0].frames[2].points.pop_back();
    QVERIFY_THROWS_EXCEPTION(FormatError, writeTrack(file, bad));
    QCOMPARE(readTrack(file).faces[0].frames[2].points.size(), std::size_t(68));  // old file intact
  }

  // ------------------------------------------------------------ importers
  void openFaceReadsPointsPoseAndIgnoresExtraColumns() {
    const Track t = importOpenFace(kData / "openface.csv");
    QCOMPARE(t.tracker, std::string("openface"));
    QCOMPARE(t.faces.size(), std::size_t(1));
    const auto& fr = t.faces[0].frames;
    QCOMPARE(fr.size(), std::size_t(3));
    QCOMPARE(fr[0].index, 0);  // OpenFace counts frames from 1
    QVERIFY(!fr[1].success);
    QVERIFY(std::abs(t.video.fps - 25.0) < 1e-6);
    for (int f : {0, 2})
      for (int i = 0; i < 68; ++i) {
        QCOMPARE(fr[f].points[i].x(), 300 + 2.5 * i + 10 * f);
        QCOMPARE(fr[f].points[i].y(), 200 + 1.5 * i - 5 * f);
      }
    QVERIFY(fr[2].pose);
    QCOMPARE(fr[2].pose->rotation.y(), -0.2);
    QCOMPARE(fr[2].pose->translation->z(), 450.0);
    QCOMPARE(fr[2].pose->source, std::string("openface"));
    QCOMPARE(fr[0].confidence, 0.98);
  }

  void openFaceErrorsNameLineAndColumn_data() {
    QTest::addColumn<QString>("file");
    QTest::addColumn<QStringList>("mentions");
    QTest::newRow("missing column")
        << "openface_missing_column.csv"
        << QStringList{"openface_missing_column.csv:1:", "'y_5'", "missing"};
    QTest::newRow("text in number")
        << "openface_text_in_number.csv"
        << QStringList{"openface_text_in_number.csv:4:", "column 20 'x_3'", "abc"};
    QTest::newRow("wrong point count")
        << "openface_wrong_point_count.csv"
        << QStringList{"openface_wrong_point_count.csv:1:", "66", "68"};
  }
  void openFaceErrorsNameLineAndColumn() {
    QFETCH(QString, file);
    QFETCH(QStringList, mentions);
    bool threw = false;
    try {
      importOpenFace(kData / file.toStdString());
    } catch (const FormatError& e) {
      threw = true;
      for (const auto& m : mentions) QVERIFY2(QString(e.what()).contains(m), e.what());
      QVERIFY(e.line() > 0);
    }
    QVERIFY(threw);
  }

  void openFaceShortRowNamesTheLine() {
    std::string text = readTextFile(kData / "openface.csv");
    text.erase(text.rfind(','));  // cut the last row's last column
    text += "\n";
    const QString m = message([&] { parseOpenFace(text, "short.csv"); });
    QVERIFY2(m.startsWith("short.csv:4:") && m.contains("columns"), qPrintable(m));
  }

  void mediaPipeMapsTo68PointsInPixels() {
    const Track t = importMediaPipe(kData / "mediapipe.json");
    QCOMPARE(t.video.width, 640);
    QCOMPARE(t.faces.size(), std::size_t(1));
    const auto& fr = t.faces[0].frames;
    QCOMPARE(fr.size(), std::size_t(3));
    QVERIFY(!fr[2].success);  // no face in the third frame
    // Landmark m was written at (m / 1000, (m % 100) / 100 + 0.01 f) normalised.
    auto expect = [&](int ibugIndex, int mp, int f) {
      const Point2 p = fr[f].points[ibugIndex];
      QVERIFY2(std::abs(p.x() - mp / 1000.0 * 640) < 1e-6, qPrintable(QString::number(ibugIndex)));
      QVERIFY(std::abs(p.y() - ((mp % 100) / 100.0 + 0.01 * f) * 480) < 1e-6);
    };
    expect(ibug::kChin, 152, 0);
    expect(ibug::kRightEyeOuter, 33, 0);
    expect(ibug::kRightEyeInner, 133, 1);
    expect(ibug::kLeftEyeInner, 362, 0);
    expect(ibug::kLeftEyeOuter, 263, 1);
    expect(ibug::kMouthRight, 61, 0);
    expect(ibug::kMouthLeft, 291, 0);
    expect(ibug::kUpperLipTop, 0, 1);
    expect(ibug::kLowerLipBottom, 17, 1);
    QCOMPARE(mediapipeToIbug().size(), std::size_t(68));
    QVERIFY(std::abs(fr[1].time - 1 / 30.0) < 1e-4);
    const QString m = message([&] { importMediaPipe(kData / "mediapipe_wrong_point_count.json"); });
    QVERIFY2(
        m.contains("mediapipe_wrong_point_count.json") && m.contains("478") && m.contains("400"),
        qPrintable(m));
    const Track sized = importMediaPipe(kData / "mediapipe.json", ImportOptions{0, 1000, 500});
    QVERIFY(std::abs(sized.faces[0].frames[0].points[ibug::kChin].x() - 152) <
            1e-6);  // 0.152 * 1000
    const QString noSize = message([&] { parseMediaPipe(R"({"frames": []})", "nosize.json"); });
    QVERIFY2(noSize.contains("width"), qPrintable(noSize));
  }

  void ptsSequenceInNaturalOrder() {
    const Track t = importTrack(ImportKind::Pts, kData / "pts_seq", ImportOptions{25, 0, 0});
    const auto& fr = t.faces[0].frames;
    QCOMPARE(fr.size(), std::size_t(3));
    // frame_1, frame_2, frame_10 were written as k = 0, 1, 2.
    for (int k = 0; k < 3; ++k) {
      QCOMPARE(fr[k].points[7].x(), 70.0 + k);
      QCOMPARE(fr[k].points[7].y(), 35.0 + 2 * k);
    }
    QCOMPARE(fr[2].time, 2 / 25.0);
    const Track l = importTrack(ImportKind::Pts, kData / "pts_list.txt");
    QCOMPARE(l.faces[0].frames.size(), std::size_t(2));
    QCOMPARE(l.faces[0].frames[1].points[0].x(), 2.0);  // frame_10 is k = 2
    const QString m = message([&] { importPtsSequence({kData / "pts_67_points.pts"}); });
    QVERIFY2(m.contains("pts_67_points.pts") && m.contains("67"), qPrintable(m));
  }

  void faceApiKeepsFacesApartByBox() {
    const Track t = importFaceApi(kData / "faceapi.json");
    QCOMPARE(t.faces.size(), std::size_t(2));
    QCOMPARE(t.video.fps, 25.0);
    // Face 0 starts around (100, 100) and stays there although it is listed second in frame 1.
    const auto& a = t.faces[0].frames;
    QCOMPARE(a.size(), std::size_t(3));
    QCOMPARE(a[1].points[0].x(), 103.0 - 40);
    QCOMPARE(a[1].confidence, 0.95);
    QVERIFY(a[1].box && a[1].box->x == 53);
    const auto& b = t.faces[1].frames;
    QCOMPARE(b.size(), std::size_t(2));
    QCOMPARE(b[1].points[0].x(), 402.0 - 40);
  }

  void importKindNames() {
    QVERIFY(importKindFromName("openface") == ImportKind::OpenFace);
    QVERIFY_THROWS_EXCEPTION(InvalidArgument, importKindFromName("dlib"));
  }

  // ------------------------------------------------------------ smoothing and statistics
  void oneEuroSmoothsNoiseAndRestartsAfterGaps() {
    Track t;
    t.video.fps = 30;
    FaceTrack f;
    Rng rng(7);
    const Points2 base = line68(200, 100, 1, 1);
    for (int i = 0; i < 60; ++i) {
      TrackFrame fr;
      fr.index = i;
      fr.time = i / 30.0;
      fr.success = i != 40;
      fr.confidence = 1;
      if (fr.success)
        for (const auto& p : base)
          fr.points.push_back(p + Point2(normal(rng, 0, 1.5), normal(rng, 0, 1.5)));
      f.frames.push_back(fr);
    }
    t.faces.push_back(f);
    const Track s = smoothTrack(t);
    const double raw = trackStats(t)[0].jitter, smooth = trackStats(s)[0].jitter;
    QVERIFY2(smooth < 0.5 * raw, qPrintable(QString("%1 vs %2").arg(smooth).arg(raw)));
    // After the failed frame 40 the filter starts again from the raw value.
    QCOMPARE(s.faces[0].frames[41].points[3], t.faces[0].frames[41].points[3]);
    QVERIFY(s.faces[0].frames[40].points.empty());
    QVERIFY(s.faces[0].frames[30].points[3] != t.faces[0].frames[30].points[3]);
    QVERIFY_THROWS_EXCEPTION(InvalidArgument, smoothTrack(t, OneEuroOptions{0, 0.1, 1}));
  }

  void statsCountFramesAndJitter() {
    Track t = sampleTrack();
    const auto s = trackStats(t);
    QCOMPARE(s[0].frames, 3);
    QCOMPARE(s[0].success, 2);
    QCOMPARE(s[0].detected, 1);
    QCOMPARE(s[0].jitterSamples, 0);  // no three consecutive successful frames
    // Uniform motion has no jitter; a zig-zag has.
    FaceTrack f;
    for (int i = 0; i < 5; ++i) {
      TrackFrame fr;
      fr.index = i;
      fr.success = true;
      fr.points = line68(100 + 4 * i, 100, 2, 0);
      f.frames.push_back(fr);
    }
    t.faces = {f};
    QVERIFY(trackStats(t)[0].jitter < 1e-9);
    QCOMPARE(trackStats(t)[0].jitterSamples, 3);
    t.faces[0].frames[2].points = line68(110, 100, 2, 0);
    QVERIFY(trackStats(t)[0].jitter > 1);
  }

  void overlayDrawsAtThePoints() {
    const Track t = sampleTrack();
    RgbImage img;
    img.width = 640;
    img.height = 480;
    img.rgb.assign(640 * 480 * 3, 0);
    drawTrackFrame(img, t, 1);  // frame 1 failed: nothing but the frame number
    const auto at = [&](const Point2& p) {
      const auto* px =
          img.pixel(static_cast<int>(std::lround(p.x())), static_cast<int>(std::lround(p.y())));
      return px[0] + px[1] + px[2];
    };
    const Points2& p = t.faces[0].frames[0].points;
    for (const auto& q : p) QCOMPARE(at(q), 0);
    drawTrackFrame(img, t, 0);
    int lit = 0;
    for (const auto& q : p) lit += at(q) > 0;
    QCOMPARE(lit, 68);
    QVERIFY(at({5, 5}) == 0);  // far from the face
  }

  void videoThatCannotBeOpenedNamesTheFile() {
    QTemporaryDir dir;
    const fs::path bogus = fs::path(dir.path().toStdString()) / "not-a-video.avi";
    writeFileAtomic(bogus, "hello");
    const QString m = message([&] { openVideo(bogus); });
    QVERIFY2(m.contains("not-a-video.avi"), qPrintable(m));
    QVERIFY(message([&] { openVideo("/nonexistent/x.avi"); }).contains("/nonexistent/x.avi"));
  }

  // ------------------------------------------------------------ plugins
  void discoveryFindsPluginsAndReportsBadManifests() {
    QTemporaryDir dir;
    test::writeFakePlugin(dir.path(), "good", "ok", -1);
    test::writeFakePlugin(dir.path(), "future", "ok", -1, 99);
    QDir().mkpath(dir.path() + "/broken");
    QFile b(dir.path() + "/broken/plugin.json");
    b.open(QIODevice::WriteOnly);
    b.write("{\"name\": \"broken\"");
    b.close();
    std::vector<std::string> problems;
    const auto found = discoverPlugins({dir.path().toStdString()}, &problems);
    QCOMPARE(found.size(), std::size_t(1));
    QCOMPARE(found[0].name, std::string("good"));
    QCOMPARE(problems.size(), std::size_t(2));
    const QString all = QString::fromStdString(problems[0] + " " + problems[1]);
    QVERIFY2(all.contains("broken/plugin.json") && all.contains("protocol 99"), qPrintable(all));
    qputenv("PERSONA_PLUGIN_PATH", dir.path().toUtf8());
    QCOMPARE(findPlugin("good", pluginSearchPath()).name, std::string("good"));
    qunsetenv("PERSONA_PLUGIN_PATH");
    const QString m = message([&] { findPlugin("nope", {dir.path().toStdString()}); });
    QVERIFY2(m.contains("nope") && m.contains("good"), qPrintable(m));
    // A manifest's identity threshold: read, 0.55 when absent, refused when not positive.
    QCOMPARE(found[0].identityThreshold, kDefaultIdentityThreshold);
    const QString manifest = dir.path() + "/good/plugin.json";
    QFile f(manifest);
    QVERIFY(f.open(QIODevice::ReadOnly));
    const QByteArray text = f.readAll();
    f.close();
    auto withThreshold = [&](const QByteArray& value) {
      QFile w(manifest);
      w.open(QIODevice::WriteOnly | QIODevice::Truncate);
      w.write(text.left(text.lastIndexOf('}')) + ", \"identity_threshold\": " + value + "}");
    };
    withThreshold("0.76");
    QCOMPARE(readPluginManifest(manifest.toStdString()).identityThreshold, 0.76);
    withThreshold("0");
    const QString bad = message([&] { readPluginManifest(manifest.toStdString()); });
    QVERIFY2(bad.contains("plugin.json") && bad.contains("identity_threshold"), qPrintable(bad));
    // The face-api plugin of the source tree is found without any option.
    bool faceapi = false;
    for (const auto& p : discoverPlugins(pluginSearchPath())) faceapi |= p.name == "faceapi";
    QVERIFY(faceapi);
  }

  void followingWithAWellBehavedPlugin() {
    QTemporaryDir dir;
    test::writeFakePlugin(dir.path(), "fake", "ok", -1);
    TrackerProcess plugin(findPlugin("fake", {dir.path().toStdString()}));
    GreyFrames frames(12);
    TrackOptions o;
    o.every = 5;
    TrackRunStats stats;
    const Track t = trackFrames(frames, plugin, o, {}, &stats);
    QVERIFY2(stats.error.empty(), stats.error.c_str());
    QCOMPARE(stats.frames, 12);
    QCOMPARE(stats.detectCalls, 3);        // frames 0, 5, 10
    QCOMPARE(stats.landmarkCalls, 9 + 3);  // 9 followed frames + a refinement after each detection
    QCOMPARE(t.faces.size(), std::size_t(1));
    QCOMPARE(t.faces[0].successCount(), 12);
    QVERIFY(t.faces[0].frames[3].source == FrameSource::Followed);
    QCOMPARE(t.tracker, std::string("fake"));
    QVERIFY(t.incomplete.empty());
    // Followed points stay where the detector put the face (the crop maps back exactly).
    const Box d = Box::around(t.faces[0].frames[0].points);
    const Box f = Box::around(t.faces[0].frames[4].points);
    QVERIFY2(std::abs(d.center().x() - f.center().x()) < 2 && std::abs(d.width - f.width) < 3,
             qPrintable(QString("%1 %2 / %3 %4")
                            .arg(d.center().x())
                            .arg(d.width)
                            .arg(f.center().x())
                            .arg(f.width)));
  }

  // A mediapipe478 plugin: the engine maps the 478 points by the importer's MediaPipe map
  // (the fake puts iBUG point i at mesh index mediapipeToIbug()[i]), keeps the mesh and the
  // plugin's pose in the track, and re-detects when a landmark crop holds no face.
  void meshSchemePluginIsMappedAndKept() {
    QTemporaryDir dir;
    QStringList map;
    for (int m : mediapipeToIbug()) map << QString::number(m);
    test::writeFakePlugin(dir.path(), "mesh", "mesh", 3, 1, map.join(','));
    const PluginManifest manifest = findPlugin("mesh", {dir.path().toStdString()});
    QCOMPARE(manifest.points, 478);
    TrackerProcess plugin(manifest);
    QCOMPARE(plugin.meshScheme(), std::string(kMediaPipeMeshScheme));
    GreyFrames frames(8);
    TrackOptions o;
    o.every = 100;
    TrackRunStats stats;
    const Track t = trackFrames(frames, plugin, o, {}, &stats);
    QVERIFY2(stats.error.empty(), stats.error.c_str());
    QCOMPARE(stats.lost, 1);         // frame 3's empty answer
    QCOMPARE(stats.detectCalls, 2);  // frame 0 and frame 3
    QCOMPARE(t.meshScheme, std::string(kMediaPipeMeshScheme));
    QCOMPARE(t.faces[0].successCount(), 8);
    // The same faces through the ibug68 fake: the mapped points are its 68 points.
    QTemporaryDir dir2;
    test::writeFakePlugin(dir2.path(), "fake", "ok", -1);
    TrackerProcess ibugPlugin(findPlugin("fake", {dir2.path().toStdString()}));
    GreyFrames frames2(8);
    const Track ref = trackFrames(frames2, ibugPlugin, o);
    QVERIFY(t.faces[0].frames[3].source == FrameSource::Detected);
    for (int i : {0, 1, 2}) {  // before the re-detection, both follow the same way
      const TrackFrame& f = t.faces[0].frames[static_cast<std::size_t>(i)];
      const TrackFrame& r = ref.faces[0].frames[static_cast<std::size_t>(i)];
      QCOMPARE(f.mesh.size(), std::size_t(478));
      QCOMPARE(f.points.size(), std::size_t(68));
      for (int k = 0; k < 68; ++k)
        QVERIFY2(
            (f.points[static_cast<std::size_t>(k)] - r.points[static_cast<std::size_t>(k)]).norm() <
                1e-6,
            qPrintable(QString("frame %1 point %2").arg(i).arg(k)));
      QVERIFY(f.pose.has_value());
      QVERIFY((f.pose->rotation - Eigen::Vector3d(0.1, 0.2, 0.3)).norm() < 1e-12);
      QVERIFY(!f.pose->translation.has_value());
      QCOMPARE(f.pose->source, std::string("mesh"));
    }
    // Mesh, scheme and pose survive the file; a mesh without its scheme is refused.
    QTemporaryDir out;
    const auto file = std::filesystem::path(out.path().toStdString()) / "t.json";
    writeTrack(file, t);
    const Track back = readTrack(file);
    QCOMPARE(back.meshScheme, t.meshScheme);
    QCOMPARE(back.faces[0].frames[5].mesh.size(), std::size_t(478));
    QVERIFY((back.faces[0].frames[5].mesh[100] - t.faces[0].frames[5].mesh[100]).norm() < 1e-3);
    QCOMPARE(back.faces[0].frames[5].pose->source, std::string("mesh"));
    QVERIFY(!back.faces[0].frames[5].pose->translation.has_value());
    Track noScheme = t;
    noScheme.meshScheme.clear();
    const QString m = message([&] { validateTrack(noScheme, "t.json"); });
    QVERIFY2(
        m.contains("t.json") && m.contains("faces[0].frames[0].mesh") && m.contains("mesh_scheme"),
        qPrintable(m));
  }

  void faceChoiceIsTrackerIndependent_data() {
    QTest::addColumn<QString>("face");
    QTest::addColumn<int>("faces");
    QTest::newRow("largest") << "largest" << 1;
    QTest::newRow("box on the left") << "box" << 1;
    QTest::newRow("identity") << "identity" << 2;
  }
  void faceChoiceIsTrackerIndependent() {
    QFETCH(QString, face);
    QFETCH(int, faces);
    QTemporaryDir dir;
    test::writeFakePlugin(dir.path(), "two", "two-faces", -1);
    TrackerProcess plugin(findPlugin("two", {dir.path().toStdString()}));
    GreyFrames frames(9);
    TrackOptions o;
    o.every = 2;  // detections at 0, 2, 4, ... list the faces in a different order each time
    o.minPersonFrames = 3;
    if (face == "box") {
      o.choice = FaceChoice::NearestBox;
      o.box = {0, 90, 90, 90};
    }
    if (face == "identity") o.choice = FaceChoice::Identity;
    const Track t = trackFrames(frames, plugin, o);
    QCOMPARE(t.faces.size(), std::size_t(faces));
    for (const auto& f : t.faces) {
      QCOMPARE(f.successCount(), 9);
      // A face stays on its side of the frame all along.
      const bool left = Box::around(f.frames[0].points).center().x() < 200;
      for (const auto& fr : f.frames) QCOMPARE(Box::around(fr.points).center().x() < 200, left);
      if (face == "largest") QVERIFY(!left);
      if (face == "box") QVERIFY(left);
    }
    if (faces == 2) {
      const bool firstLeft = Box::around(t.faces[0].frames[0].points).center().x() < 200;
      const bool secondLeft = Box::around(t.faces[1].frames[0].points).center().x() < 200;
      QVERIFY(firstLeft != secondLeft);
      QCOMPARE(t.faces[1].label, std::string("person 2"));
    }
  }

  // Two faces one after the other whose descriptors are 0.63 apart: one person for a
  // tracker whose own identity threshold is 0.7 (human's descriptors are on another scale
  // than face-api's), two for the default 0.55 and when TrackOptions gives 0.5 itself.
  void identityThresholdIsTheTrackersUnlessGiven() {
    const auto a = [](int) { return Box{100, 80, 90, 90}; };
    const auto b = [](int) { return Box{200, 90, 90, 90}; };
    const std::vector<ScriptedFaces::Face> faces = {{0, 11, a}, {12, 23, b}};
    const std::vector<std::vector<float>> descriptors = {{1, 0, 0, 0}, {0.8f, 0.6f, 0, 0}};
    TrackOptions o;
    o.choice = FaceChoice::Identity;
    o.every = 4;
    o.minPersonFrames = 3;
    auto persons = [&](double trackerThreshold, double optionThreshold) {
      ScriptedFaces tracker(faces, descriptors, trackerThreshold);
      TrackOptions oo = o;
      oo.identityThreshold = optionThreshold;
      return trackFrames(GreyOpener{24}, tracker, oo).faces.size();
    };
    QCOMPARE(persons(0.7, 0), std::size_t(1));
    QCOMPARE(persons(kDefaultIdentityThreshold, 0), std::size_t(2));
    QCOMPARE(persons(0.7, 0.5), std::size_t(2));
    QCOMPARE(persons(kDefaultIdentityThreshold, 0.7), std::size_t(1));
    o.identityThreshold = -1;
    QVERIFY(message([&] { o.check(); }).contains("identityThreshold"));
  }

  // A face chosen in frame 20 that appears only at frame 6, with another face present all
  // along elsewhere: followed forward and backward from 20, frames 0-5 stay empty (the other
  // face is never taken for it), and the frames before 20 are read in blocks of 5.
  void followsBothWaysFromTheChosenFrame() {
    const auto a = [](int i) { return Box{100.0 + 2 * i, 80, 90, 90}; };
    const auto b = [](int) { return Box{280, 150, 80, 80}; };
    ScriptedFaces tracker({{6, 29, a}, {0, 29, b}});
    GreyOpener open{30};
    TrackOptions o;
    o.choice = FaceChoice::NearestBox;
    o.box = a(20);
    o.at = 20;
    o.every = 4;
    o.backwardBytes = 5 * kGreyFrameBytes;
    TrackRunStats stats;
    const Track t = trackFrames(open, tracker, o, {}, &stats);
    QVERIFY2(stats.error.empty(), stats.error.c_str());
    QCOMPARE(stats.frames, 30);
    QCOMPARE(*open.opened, 4);  // the forward pass kept 15-19; blocks 10-14, 5-9, 0-4 read again
    QCOMPARE(t.faces.size(), std::size_t(1));
    const FaceTrack& f = t.faces[0];
    QCOMPARE(f.frames.size(), std::size_t(30));
    for (int i = 0; i < 30; ++i) {
      QCOMPARE(f.frames[static_cast<std::size_t>(i)].index, i);
      const auto c = centreAt(f, i);
      QVERIFY2(c.has_value() == (i >= 6), qPrintable(QString("frame %1").arg(i)));
      if (c)
        QVERIFY2((*c - a(i).center()).norm() < 1.0,
                 qPrintable(QString("frame %1: %2,%3").arg(i).arg(c->x()).arg(c->y())));
    }
    QVERIFY(f.frames[20].source == FrameSource::Detected);
    // Choosing it at frame 0 instead finds nobody there and takes the face nearest the box
    // at the first detection: the other one, which is why a later frame must be choosable.
    o.at = 0;
    const Track first = trackFrames(GreyOpener{30}, tracker, o);
    QVERIFY((*centreAt(first.faces[0], 0) - b(0).center()).norm() < 1.0);
  }

  // Two faces crossing (one passes above the other): chosen after the crossing, the face is
  // the same person in every frame, before and after the chosen one.
  void followsTheChosenOfTwoCrossingFaces_data() {
    QTest::addColumn<int>("at");
    QTest::addColumn<bool>("left");
    QTest::newRow("left-to-right, chosen at 30") << 30 << true;
    QTest::newRow("right-to-left, chosen at 30") << 30 << false;
    QTest::newRow("left-to-right, chosen at 39 (last)") << 39 << true;
    QTest::newRow("right-to-left, chosen at 0") << 0 << false;
  }
  void followsTheChosenOfTwoCrossingFaces() {
    QFETCH(int, at);
    QFETCH(bool, left);
    const auto a = [](int i) { return Box{20.0 + 7 * i, 60, 80, 80}; };
    const auto b = [](int i) { return Box{293.0 - 7 * i, 110, 80, 80}; };
    ScriptedFaces tracker({{0, 39, a}, {0, 39, b}});
    const auto& chosen = left ? a : b;
    TrackOptions o;
    o.choice = FaceChoice::NearestBox;
    o.box = chosen(at);
    o.at = at;
    o.every = 3;
    o.backwardBytes = 7 * kGreyFrameBytes;
    TrackRunStats stats;
    const Track t = trackFrames(GreyOpener{40}, tracker, o, {}, &stats);
    QVERIFY2(stats.error.empty(), stats.error.c_str());
    QCOMPARE(t.faces[0].frames.size(), std::size_t(40));
    for (int i = 0; i < 40; ++i) {
      const auto c = centreAt(t.faces[0], i);
      QVERIFY2(c && (*c - chosen(i).center()).norm() < 1.0, qPrintable(QString("frame %1").arg(i)));
    }
  }

  // A face the detector finds only at frame 20 (face-api's tiny detector misses some faces
  // on most frames): followed back into frames 0-19 and on through every re-detection that
  // misses it, in all 60 frames, where it is. Leaving at frame 44, it is lost there.
  void followsAFaceTheDetectorMisses() {
    const auto a = [](int i) { return Box{60.0 + 3 * i, 80, 90, 90}; };
    ScriptedFaces tracker({{0, 59, a, [](int i) { return i == 20; }}});
    TrackOptions o;
    o.every = 5;
    TrackRunStats stats;
    // Progress counts the 20 frames followed back as work too: it never goes backwards, and
    // reaches 1 only when they are done.
    std::vector<std::pair<double, std::string>> reports;
    const Progress progress([&](double f, const std::string& m) { reports.emplace_back(f, m); });
    const Track t = trackFrames(GreyOpener{60}, tracker, o, progress, &stats);
    QVERIFY2(stats.error.empty(), stats.error.c_str());
    QCOMPARE(stats.frames, 60);
    QVERIFY(!reports.empty());
    for (std::size_t k = 1; k < reports.size(); ++k)
      QVERIFY(reports[k].first >= reports[k - 1].first);
    QVERIFY(std::abs(reports.back().first - 1.0) < 1e-9);
    QVERIFY2(QString::fromStdString(reports.back().second).startsWith("following back"),
             reports.back().second.c_str());
    const auto forwardDone = std::find_if(reports.begin(), reports.end(),
                                          [](const auto& r) { return r.second == "frame 60/60"; });
    QVERIFY(forwardDone != reports.end() && forwardDone->first < 0.8);  // 60 of 80 frames
    const FaceTrack& f = t.faces[0];
    QCOMPARE(f.successCount(), 60);
    for (int i = 0; i < 60; ++i) {
      const auto c = centreAt(f, i);
      QVERIFY2(c && (*c - a(i).center()).norm() < 1.0, qPrintable(QString("frame %1").arg(i)));
      QVERIFY2((f.frames[static_cast<std::size_t>(i)].source == FrameSource::Detected) == (i == 20),
               qPrintable(QString("frame %1").arg(i)));
    }
    QCOMPARE(stats.followedBack, 20);
    QCOMPARE(stats.keptUndetected, 7);  // the re-detections at 25, 30, ..., 55
    // Every frame up to 20, then every 5th; each that misses the face is tried again inside
    // the border (TrackOptions::detectPad).
    QCOMPARE(stats.detectCalls, 2 * (21 + 7) - 1);
    QCOMPARE(stats.lost, 0);

    // A face walking out of the 400-pixel-wide frame, which the scripted landmark net would
    // follow beyond the edge: lost once most of its crop is outside. The crop for frame i is
    // about the face's box of frame i - 1, x from 55 + 5 i, 90 wide: half inside near i = 60
    // (without the rule it would be followed to the last frame).
    const auto out = [](int i) { return Box{60.0 + 5 * i, 80, 90, 90}; };
    ScriptedFaces walking({{0, 99, out, [](int i) { return i == 0; }}});
    const Track walked = trackFrames(GreyOpener{100}, walking, o, {}, &stats);
    int last = -1;
    for (int i = 0; i < 100; ++i)
      if (centreAt(walked.faces[0], i)) last = i;
    QVERIFY2(last >= 57 && last <= 61, qPrintable(QString::number(last)));

    ScriptedFaces leaving({{0, 43, a, [](int i) { return i == 20; }}});
    const Track gone = trackFrames(GreyOpener{60}, leaving, o, {}, &stats);
    for (int i = 0; i < 60; ++i)
      QVERIFY2(centreAt(gone.faces[0], i).has_value() == (i <= 43),
               qPrintable(QString("frame %1").arg(i)));
    QCOMPARE(stats.lost, 1);  // at 44; then detection on every frame, finding nobody
    QCOMPARE(stats.detectCalls, 2 * (21 + 4 + 1 + 15) - 1);  // up to 20; 25-40; 44; 45-59
  }

  // The face of followsAFaceTheDetectorMisses (found by the detector only at frame 20),
  // followed at most 0.5 s (13 frames at 25 fps) away from that detection: forward up to the
  // re-detection at 35, which drops it (35 - 20 > 13), and back to frame 7.
  void followsAFaceNoDetectionConfirmsAtMostMaxUndetected() {
    const auto a = [](int i) { return Box{60.0 + 3 * i, 80, 90, 90}; };
    ScriptedFaces tracker({{0, 59, a, [](int i) { return i == 20; }}});
    TrackOptions o;
    o.every = 5;
    QCOMPARE(o.maxUndetected, 3.0);
    o.maxUndetected = 0.5;
    TrackRunStats stats;
    const Track t = trackFrames(GreyOpener{60}, tracker, o, {}, &stats);
    QVERIFY2(stats.error.empty(), stats.error.c_str());
    for (int i = 0; i < 60; ++i)
      QVERIFY2(centreAt(t.faces[0], i).has_value() == (i >= 7 && i < 35),
               qPrintable(QString("frame %1").arg(i)));
    QCOMPARE(stats.unconfirmed, 2);     // at 35, and following back onto frame 6
    QCOMPARE(stats.keptUndetected, 2);  // the re-detections at 25 and 30
    QCOMPARE(stats.followedBack, 13);   // frames 7-19

    o.maxUndetected = -1;
    QVERIFY(message([&] { o.check(); }).contains("maxUndetected"));
  }

  // A tracker with a habit that is not mirror-symmetric: every point 2 px to the image's
  // right and sheared (x + 0.05 (y - 150)). On the mirrored frame the habit is the same in
  // that frame's pixels, so mirrored back it is the opposite, and the average cancels it.
  void mirrorAveragingCancelsALopsidedHabit() {
    struct Habit : LandmarkTracker {
      Box face{120, 60, 160, 180};
      int calls = 0, mirroredCalls = 0;
      std::string name() const override { return "habit"; }
      bool hasDescriptors() const override { return false; }
      // The true points of the face in an image, mirrored or not; each point i is the
      // subject's point i, as a tracker reports it.
      Points2 truth(bool mirrored) const {
        Points2 p = ScriptedFaces::shape(face);
        if (!mirrored) return p;
        Points2 m(p.size());
        for (int i = 0; i < ibug::kCount; ++i) {
          const Point2& q = p[static_cast<std::size_t>(ibug::mirror(i))];
          m[static_cast<std::size_t>(i)] = Point2(kFrameWidth - q.x(), q.y());
        }
        return m;
      }
      Points2 biased(const RgbImage& image) {
        const bool mirrored = image.pixel(0, 0)[0] < image.pixel(image.width - 1, 0)[0];
        ++(mirrored ? mirroredCalls : calls);
        Points2 p = truth(mirrored);
        for (Point2& q : p) q.x() += 2.0 + 0.05 * (q.y() - 150.0);
        return p;
      }
      std::vector<DetectedFace> detect(int, const RgbImage& image, bool) override {
        DetectedFace d;
        d.box = face;
        d.score = 0.9;
        d.points = biased(image);
        return {d};
      }
      std::vector<FaceLandmarks> landmarks(int, const RgbImage& image,
                                           const std::vector<Box>& boxes) override {
        std::vector<FaceLandmarks> out(boxes.size());
        for (auto& lm : out) lm.points = biased(image);
        return out;
      }
    };
    TrackOptions o;
    o.every = 5;
    QVERIFY(!o.mirror);
    Habit plain;
    GradientFrames a(10);
    const Track off = trackFrames(a, plain, o, {}, nullptr);
    QCOMPARE(plain.mirroredCalls, 0);
    o.mirror = true;
    Habit habit;
    GradientFrames b(10);
    TrackRunStats stats;
    const Track on = trackFrames(b, habit, o, {}, &stats);
    QCOMPARE(habit.mirroredCalls, habit.calls - 2);  // every landmark call; not the 2 detections
    QCOMPARE(stats.landmarkCalls, 2 * (habit.calls - 2));
    const Points2 truth = habit.truth(false);
    double worstOff = 0, worstOn = 0;
    for (int f = 0; f < 10; ++f)
      for (int i = 0; i < ibug::kCount; ++i) {
        const auto k = static_cast<std::size_t>(i);
        worstOff = std::max(
            worstOff,
            (off.faces[0].frames[static_cast<std::size_t>(f)].points[k] - truth[k]).norm());
        worstOn = std::max(
            worstOn, (on.faces[0].frames[static_cast<std::size_t>(f)].points[k] - truth[k]).norm());
      }
    QVERIFY2(worstOff > 5.0, qPrintable(QString::number(worstOff)));
    QVERIFY2(worstOn < 1e-9, qPrintable(QString::number(worstOn)));
  }

  // A close-up: the face fills 80 % of the frame's width, and the detector (like face-api's
  // tiny one on the generator's renders) misses faces filling more than 60 % of the image.
  // Inside the default border (0.25 of the frame on each side: 600 px wide) it fills 53 %
  // and is found at every re-detection, at the right place in the frame; without the border
  // it is never found. A face small in the frame is found as the frame is, with no second
  // call.
  void detectsAFaceThatFillsTheFrameInsideABorder() {
    const auto close = [](int i) { return Box{40.0 + i, 20, 320, 260}; };
    ScriptedFaces tracker({{0, 39, close, {}, 0.6}});
    TrackOptions o;
    o.every = 5;
    QCOMPARE(o.detectPad, 0.25);
    TrackRunStats stats;
    const Track t = trackFrames(GreyOpener{40}, tracker, o, {}, &stats);
    QVERIFY2(stats.error.empty(), stats.error.c_str());
    QCOMPARE(t.faces.size(), std::size_t(1));
    const FaceTrack& f = t.faces[0];
    QCOMPARE(f.successCount(), 40);
    for (int i = 0; i < 40; ++i) {
      const auto c = centreAt(f, i);
      QVERIFY2(c && (*c - close(i).center()).norm() < 1.0, qPrintable(QString("frame %1").arg(i)));
      QVERIFY2(
          (f.frames[static_cast<std::size_t>(i)].source == FrameSource::Detected) == (i % 5 == 0),
          qPrintable(QString("frame %1").arg(i)));
    }
    QCOMPARE(stats.borderDetections, 8);  // frames 0, 5, ..., 35
    QCOMPARE(stats.detectCalls, 16);      // each as the frame is, then inside the border
    QCOMPARE(stats.keptUndetected, 0);

    o.detectPad = 0;
    ScriptedFaces plain({{0, 39, close, {}, 0.6}});
    const Track none = trackFrames(GreyOpener{40}, plain, o, {}, &stats);
    QVERIFY(none.faces.empty() || none.faces[0].successCount() == 0);
    QCOMPARE(stats.borderDetections, 0);

    o.detectPad = 0.25;
    const auto small = [](int) { return Box{150, 100, 90, 90}; };
    ScriptedFaces wide({{0, 39, small, {}, 0.6}});
    const Track found = trackFrames(GreyOpener{40}, wide, o, {}, &stats);
    QCOMPARE(found.faces[0].successCount(), 40);
    QCOMPARE(stats.detectCalls, 8);
    QCOMPARE(stats.borderDetections, 0);

    o.detectPad = 2.5;
    QVERIFY(message([&] { o.check(); }).contains("detectPad"));
  }

  // Two persons told apart by descriptors, one of them detected only at frames 0 and 12:
  // both are followed in every frame, as two faces, not three (the one the detector misses
  // is not doubled, nor taken for a new person where it is detected again).
  void identityKeepsAPersonTheDetectorMisses() {
    const auto a = [](int) { return Box{40, 80, 90, 90}; };
    const auto b = [](int) { return Box{250, 90, 90, 90}; };
    ScriptedFaces tracker({{0, 29, a}, {0, 29, b, [](int i) { return i == 0 || i == 12; }}},
                          {{1, 0, 0, 0}, {0, 1, 0, 0}}, kDefaultIdentityThreshold);
    TrackOptions o;
    o.choice = FaceChoice::Identity;
    o.every = 4;
    o.minPersonFrames = 3;
    TrackRunStats stats;
    const Track t = trackFrames(GreyOpener{30}, tracker, o, {}, &stats);
    QCOMPARE(t.faces.size(), std::size_t(2));
    std::vector<bool> isA;
    for (const auto& f : t.faces) {
      QCOMPARE(f.successCount(), 30);
      isA.push_back((*centreAt(f, 0) - a(0).center()).norm() < 1.0);
      const Box want = isA.back() ? a(0) : b(0);
      for (int i = 0; i < 30; ++i)
        QVERIFY2((*centreAt(f, i) - want.center()).norm() < 1.0,
                 qPrintable(QString("frame %1").arg(i)));
    }
    QVERIFY(isA[0] != isA[1]);
    QCOMPARE(stats.keptUndetected, 6);  // b at the re-detections 4, 8, 16, 20, 24, 28
  }

  // A scene cut drops the faces followed so far: a face the detector misses after the cut is
  // not followed on across it, nor back across it from the first detection.
  void sceneCutDropsAFaceTheDetectorMisses() {
    const auto box = [](int) { return Box{100, 80, 90, 90}; };
    auto tracked = [&](std::function<bool(int)> detectable, int& cuts) {
      ScriptedFaces tracker({{0, 11, box, std::move(detectable)}});
      TrackRunStats stats;
      // A cut at 6; read again from the first frame when following back.
      const Track t = trackFrames([] { return std::make_unique<CutFrames>(12, 6); }, tracker,
                                  TrackOptions{}, {}, &stats);
      cuts = stats.sceneCuts;
      QString frames;
      for (int i = 0; i < 12; ++i) frames += centreAt(t.faces[0], i) ? 'x' : '.';
      return frames;
    };
    int cuts = 0;
    QCOMPARE(tracked([](int i) { return i == 0 || i == 9; }, cuts), QString("xxxxxx...xxx"));
    QCOMPARE(cuts, 1);
    QCOMPARE(tracked([](int i) { return i == 8; }, cuts), QString("......xxxxxx"));
    QCOMPARE(cuts, 2);  // the cut seen forward, and again following back from frame 8
  }

  void followingFromAFrameIsChecked() {
    ScriptedFaces tracker({{0, 9, [](int) { return Box{100, 80, 90, 90}; }}});
    TrackOptions o;
    o.choice = FaceChoice::NearestBox;
    o.box = {100, 80, 90, 90};
    o.at = 12;
    const QString past = message([&] { trackFrames(GreyOpener{10}, tracker, o); });
    QVERIFY2(past.contains("no frame 12") && past.contains("it has 10"), qPrintable(past));
    GreyFrames once(10);
    o.at = 3;
    const QString reader = message([&] { trackFrames(once, tracker, o); });
    QVERIFY2(reader.contains("at"), qPrintable(reader));
    o.choice = FaceChoice::Largest;
    const QString largest = message([&] { o.check(); });
    QVERIFY2(largest.contains("at") && largest.contains("NearestBox"), qPrintable(largest));
  }

  void sceneCutForcesDetection() {
    QTemporaryDir dir;
    test::writeFakePlugin(dir.path(), "fake", "ok", -1);
    TrackerProcess plugin(findPlugin("fake", {dir.path().toStdString()}));
    CutFrames frames(8, 5);
    TrackRunStats stats;
    trackFrames(frames, plugin, TrackOptions{}, {}, &stats);
    QCOMPARE(stats.sceneCuts, 1);
    QCOMPARE(stats.detectCalls, 2);  // frame 0 and the cut at frame 5
  }

  void pluginFailuresNamePluginAndFrameAndKeepFrames_data() {
    QTest::addColumn<QString>("mode");
    QTest::addColumn<QStringList>("mentions");
    QTest::newRow("crash") << "crash" << QStringList{"crashed", "exit code 7", "boom at frame 3"};
    QTest::newRow("hang") << "hang" << QStringList{"timeout", "0.5 s"};
    QTest::newRow("malformed") << "malformed" << QStringList{"malformed", "this is not json"};
    QTest::newRow("wrong point count") << "wrong-count" << QStringList{"malformed", "expected 136"};
  }
  void pluginFailuresNamePluginAndFrameAndKeepFrames() {
    QFETCH(QString, mode);
    QFETCH(QStringList, mentions);
    QTemporaryDir dir;
    test::writeFakePlugin(dir.path(), "fake-" + mode, mode, 3);
    PluginProcessOptions po;
    po.frameTimeout = 0.5;
    TrackerProcess plugin(findPlugin(("fake-" + mode).toStdString(), {dir.path().toStdString()}),
                          po);
    GreyFrames frames(8);
    TrackOptions o;
    o.every = mode == "wrong-count" ? 1 : 10;  // wrong-count misbehaves on a detect request
    TrackRunStats stats;
    const Track t = trackFrames(frames, plugin, o, {}, &stats);
    const QString e = QString::fromStdString(stats.error);
    QVERIFY2(e.contains("plugin 'fake-" + mode + "'") && e.contains("frame 3"), qPrintable(e));
    for (const auto& m : mentions) QVERIFY2(e.contains(m), qPrintable(e));
    QCOMPARE(stats.frames, 3);
    QCOMPARE(t.faces.size(), std::size_t(1));
    QCOMPARE(t.faces[0].frames.size(), std::size_t(3));
    QCOMPARE(t.faces[0].successCount(), 3);
    QVERIFY(QString::fromStdString(t.incomplete).contains("frame 3"));
    // The process is gone; asking again fails at once with the reason.
    RgbImage img;
    img.width = 4;
    img.height = 4;
    img.rgb.assign(48, 0);
    const QString again = message([&] { plugin.detect(4, img, false); });
    QVERIFY2(again.contains("no longer running"), qPrintable(again));
  }

  void pluginThatDiesAtStartUp() {
    QTemporaryDir dir;
    test::writeFakePlugin(dir.path(), "dies", "startup-crash", -1);
    bool threw = false;
    try {
      TrackerProcess p(findPlugin("dies", {dir.path().toStdString()}));
    } catch (const PluginError& e) {
      threw = true;
      const QString m = e.what();
      QVERIFY2(m.contains("plugin 'dies' during start-up") && m.contains("exit code 5") &&
                   m.contains("cannot load models"),
               qPrintable(m));
      QCOMPARE(e.frame(), -1);
    }
    QVERIFY(threw);
  }
};

QTEST_GUILESS_MAIN(TestTrack)
#include "test_track.moc"
