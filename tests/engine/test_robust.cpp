// Regression tests of the reliability findings (issue 12): hostile files must give clear
// errors naming the file and field, never hang, crash, wrap integers or abort a batch.
#include <sys/stat.h>

#include <QtTest>
#include <chrono>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <thread>

#include "core/json_fields.h"
#include "persona/core/files.h"
#include "persona/core/image.h"
#include "persona/core/pts.h"
#include "persona/core/text.h"
#include "persona/learn/model.h"
#include "persona/learn/synthetic.h"
#include "persona/learn/training.h"
#include "persona/prep/preprocessor.h"
#include "persona/prep/work_folder.h"
#include "persona/scan/bosphorus.h"
#include "persona/synth/generator.h"
#include "persona/track/follow.h"
#include "persona/track/importers.h"
#include "persona/track/track.h"
#include "support/test_support.h"

using namespace persona;
using persona::test::expectError;
using persona::test::TempDir;
namespace fs = std::filesystem;

namespace {
// A minimal valid track file with `video` and `frame` patched in.
std::string trackText(const std::string& video, const std::string& index = "0",
                      const std::string& version = "1") {
  return R"({"format": "persona-track", "version": )" + version + R"(, "tracker": "t", "video": )" +
         video + R"(, "faces": [{"id": 0, "label": "a", "frames": [{"index": )" + index +
         R"(, "time": 0, "success": false, "confidence": 0, "source": "detected"}]}]})";
}
const std::string kVideo =
    R"({"path": "v.avi", "fps": 25, "width": 720, "height": 528, "frame_count": 1})";

std::string openFaceHeader() {
  std::string h = "frame, face_id, timestamp, confidence, success";
  for (int i = 0; i < 68; ++i) h += ", x_" + std::to_string(i);
  for (int i = 0; i < 68; ++i) h += ", y_" + std::to_string(i);
  return h + "\n";
}
std::string openFaceRow(const std::string& frame, const std::string& face = "0") {
  std::string r = frame + ", " + face + ", 0.0, 0.9, 1";
  for (int i = 0; i < 136; ++i) r += ", " + std::to_string(100 + i);
  return r + "\n";
}

std::string faceApiWithBox(const std::string& box) {
  std::string pos;
  for (int i = 0; i < 68; ++i)
    pos += std::string(i ? "," : "") + "{\"_x\": " + std::to_string(10 + i) + ", \"_y\": 20}";
  return R"([[{"detection": {"_score": 0.9, "_box": )" + box +
         R"(}, "landmarks": {"_positions": [)" + pos + "]}}]]";
}

std::string mediaPipeFrame(const std::string& frame) {
  std::string lm;
  for (int i = 0; i < 478; ++i) lm += std::string(i ? "," : "") + R"({"x": 0.5, "y": 0.5, "z": 0})";
  return R"({"width": 640, "height": 480, "fps": 30, "frames": [{"frame": )" + frame +
         R"(, "face_landmarks": [[)" + lm + "]]}]}";
}

ScanFiles fakeScan(const fs::path& dir, const std::string& stem) {
  ScanFiles f;
  f.id = ScanId::parse(stem);
  f.bnt = dir / (stem + ".bnt");  // does not exist: the scan fails at once
  return f;
}
}  // namespace

class TestRobust : public QObject {
  Q_OBJECT

 private slots:
  // ---------------------------------------------------------------- reading files
  void readersOpenOnlyRegularFiles() {
    TempDir tmp;
    const fs::path fifo = tmp.path / "pipe.pts";
    QCOMPARE(::mkfifo(fifo.c_str(), 0600), 0);
    const auto t0 = std::chrono::steady_clock::now();
    // No writer ever opens the FIFO: a blocking open or read would hang here.
    expectError([&] { readPts(fifo); }, "pipe.pts", "named pipe");
    expectError([&] { readTrack(fifo); }, "named pipe");
    expectError([&] { readBnt(fifo); }, "named pipe");
    expectError([&] { importTrack(ImportKind::OpenFace, fifo, {}); }, "named pipe");
    QVERIFY(std::chrono::steady_clock::now() - t0 < std::chrono::seconds(5));
    expectError([&] { readTextFile("/dev/zero"); }, "/dev/zero", "device");
    expectError([&] { readPts(tmp.path); }, "a directory");
    try {
      readTextFile(fifo);
      QFAIL("a FIFO was read");
    } catch (const IoError&) {
    }
  }

  void readsAreBoundedByTheFormat() {
    TempDir tmp;
    const fs::path big = tmp.path / "big.pts";
    writeFileAtomic(big, std::string(kMaxLandmarkFileBytes + 1, ' '));
    try {
      readPts(big);
      QFAIL("an oversized .pts was read");
    } catch (const FormatError& e) {
      QVERIFY2(std::string(e.what()).find("more than") != std::string::npos, e.what());
    }
  }

  void namesFromFilesStayInsideTheirFolder() {
    TempDir tmp;
    QVERIFY(resolveInside(tmp.path, "a/b.png", "x.bnt", "image name") == tmp.path / "a/b.png");
    expectError([&] { resolveInside(tmp.path, "../../../../etc/passwd", "x.bnt", "image name"); },
                "x.bnt: image name", "leads out");
    expectError([&] { resolveInside(tmp.path, "a/../../b", "x.bnt", "image name"); }, "leads out");
    expectError([&] { resolveInside(tmp.path, "/dev/zero", "x.bnt", "image name"); }, "absolute");
    expectError([&] { resolveInside(tmp.path, "", "x.bnt", "image name"); }, "empty");

    // The photo a .bnt names.
    BntGrid g;
    g.rows = g.cols = 1;
    g.x = g.y = g.z = g.u = g.v = {0.0};
    g.imageName = "../../../../etc/passwd";
    writeBnt(tmp.path / "s.bnt", g);
    const BntGrid back = readBnt(tmp.path / "s.bnt");
    expectError([&] { bntImagePath(tmp.path / "s.bnt", back); }, "s.bnt: image name", "leads out");

    // The lines of a pts list.
    writeFileAtomic(tmp.path / "list.txt", "# frames\nok.pts\n../../../../etc/passwd\n");
    expectError([&] { listPtsSequence(tmp.path / "list.txt"); }, "list.txt:3", "leads out");
    writeFileAtomic(tmp.path / "list2.txt", "/dev/zero\n");
    expectError([&] { listPtsSequence(tmp.path / "list2.txt"); }, "list2.txt:1", "absolute");
  }

  void videoMustBeARegularFile() {
    TempDir tmp;
    const fs::path fifo = tmp.path / "v.avi";
    QCOMPARE(::mkfifo(fifo.c_str(), 0600), 0);
    expectError([&] { openVideo(fifo); }, "v.avi");
  }

  // ---------------------------------------------------------------- integers
  void checkedIntegerReader() {
    const std::string file = "f.json";
    const detail::JsonFields rd{file};
    const auto j = nlohmann::json::parse(
        R"({"a": 4294967297, "b": 1e12, "c": 2.5, "d": -1, "e": 7, "f": 3.0})");
    expectError([&] { rd.integer(j["a"], "a"); }, "f.json: a", "4294967297");
    expectError([&] { rd.integer(j["b"], "b"); }, "f.json: b");
    expectError([&] { rd.integer(j["c"], "c"); }, "f.json: c");
    expectError([&] { rd.integer(j["d"], "d", 0); }, "f.json: d", ">= 0");
    QCOMPARE(rd.integer(j["e"], "e", 0), 7);
    QCOMPARE(rd.wholeNumber(j["f"], "f"), 3);
    expectError([&] { rd.wholeNumber(j["c"], "c"); }, "f.json: c", "2.5");
    expectError([&] { rd.wholeNumber(j["b"], "b"); }, "f.json: b");
    QVERIFY(!detail::wholeInt(3e9));
    QVERIFY(!detail::wholeInt(std::nan("")));
    QCOMPARE(*detail::wholeInt(-5.0), -5);
  }

  void trackIntegersAndVideo() {
    QVERIFY(parseTrack(trackText(kVideo), "t.json").faces.size() == 1);
    expectError([&] { parseTrack(trackText(kVideo, "4294967297"), "t.json"); }, "t.json",
                "faces[0].frames[0].index");
    expectError([&] { parseTrack(trackText(kVideo, "0", "4294967297"), "t.json"); },
                "t.json: version");
    expectError(
        [&] {
          parseTrack(
              trackText(R"({"path": "", "fps": 0, "width": 1, "height": 1, "frame_count": 1})"),
              "t.json");
        },
        "t.json: video.fps");
    expectError(
        [&] {
          parseTrack(
              trackText(R"({"path": "", "fps": 25, "width": -1, "height": 1, "frame_count": 1})"),
              "t.json");
        },
        "t.json: video.width");
    // Numbers beyond double and type errors name the file, not "[json.exception...]".
    expectError([&] { parseTrack(trackText(kVideo, "1e400"), "t.json"); }, "t.json");
    std::string badUtf8 = trackText(kVideo);
    badUtf8.replace(badUtf8.find("\"a\""), 3, "\"\xff\"");  // a label that is not UTF-8
    expectError([&] { parseTrack(badUtf8, "t.json"); }, "t.json");
  }

  void modelVersionIsChecked() {
    const std::string m = R"({"format": "persona-model", "version": 4294967297})";
    expectError([&] { parseModel(m, "m.json"); }, "m.json: version", "4294967297");
    expectError([&] { parseModel(R"({"format": "persona-model", "version": 1e400})", "m.json"); },
                "m.json");
  }

  void openFaceIntegersBomAndEmpty() {
    const std::string h = openFaceHeader();
    QCOMPARE(parseOpenFace(h + openFaceRow("1"), "o.csv", {}).faces.size(), std::size_t(1));
    expectError([&] { parseOpenFace(h + openFaceRow("3e9"), "o.csv", {}); }, "o.csv:2", "'frame'");
    expectError([&] { parseOpenFace(h + openFaceRow("2.5"), "o.csv", {}); }, "o.csv:2", "'frame'");
    expectError([&] { parseOpenFace(h + openFaceRow("1", "1e12"), "o.csv", {}); }, "o.csv:2",
                "'face_id'");
    // A spreadsheet's byte-order mark is not part of the first column's name.
    const Track t = parseOpenFace("\xEF\xBB\xBF" + h + openFaceRow("1"), "o.csv", {});
    QCOMPARE(t.faces.at(0).frames.size(), std::size_t(1));
    expectError([&] { parseOpenFace(h, "o.csv", {}); }, "o.csv", "no data rows");
  }

  void mediaPipeFrameMustBeWhole() {
    QCOMPARE(parseMediaPipe(mediaPipeFrame("2"), "m.json", {}).faces.at(0).frames.at(0).index, 2);
    expectError([&] { parseMediaPipe(mediaPipeFrame("2.5"), "m.json", {}); },
                "m.json: frames[0].frame", "2.5");
    expectError([&] { parseMediaPipe(mediaPipeFrame("4294967297"), "m.json", {}); },
                "m.json: frames[0].frame");
  }

  void faceApiBoxWithoutFields() {
    // Was an out-of-bounds read (a const operator[] on a missing key).
    QVERIFY(parseFaceApi(faceApiWithBox(R"({"_x": 1, "_y": 2, "_width": 30, "_height": 40})"),
                         "f.json", {})
                .faces.at(0)
                .frames.at(0)
                .box);
    QVERIFY(
        parseFaceApi(faceApiWithBox(R"({"x": 1, "y": 2, "width": 30, "height": 40})"), "f.json", {})
            .faces.at(0)
            .frames.at(0)
            .box);
    expectError(
        [&] {
          parseFaceApi(faceApiWithBox(R"({"_y": 2, "_width": 30, "_height": 40})"), "f.json", {});
        },
        "f.json: frames[0].faces[0].detection._box.x", "missing");
    expectError([&] { parseFaceApi(faceApiWithBox(R"({})"), "f.json", {}); }, "f.json", "missing");
    expectError([&] { parseFaceApi(faceApiWithBox(R"([1, 2])"), "f.json", {}); },
                "f.json: frames[0].faces[0].detection._box");
    expectError(
        [&] {
          parseFaceApi(faceApiWithBox(R"({"_x": "a", "_y": 2, "_width": 30, "_height": 40})"),
                       "f.json", {});
        },
        "f.json: frames[0].faces[0].detection._box._x");
  }

  // ---------------------------------------------------------------- clear errors
  void implausiblePtsCoordinates() {
    std::string pts = "version: 1\nn_points: 68\n{\n";
    for (int i = 0; i < 68; ++i) pts += i == 5 ? "1e308 2\n" : "1 2\n";
    pts += "}\n";
    expectError([&] { parsePts(pts, "a.pts"); }, "a.pts:9", "implausible");
  }

  void pngThatIsAJpeg() {
    TempDir tmp;
    writeFileAtomic(tmp.path / "photo.png", std::string("\xff\xd8\xff\xe0\x00\x10JFIF\x00", 11));
    expectError([&] { readImage(tmp.path / "photo.png"); }, "photo.png", "JPEG");
  }

  void outIntoADirectory() {
    TempDir tmp;
    fs::create_directories(tmp.path / "out");
    expectError([&] { writeFileAtomic(tmp.path / "out", "x"); }, "out", "is a directory");
  }

  void prepResultNumberOverflow() {
    expectError(
        [&] { parseScanResult(R"({"format": "persona-prep", "version": 1e400})", "r.json"); },
        "r.json");
    expectError(
        [&] { parseScanResult("{\"format\": \"persona-prep\", \"scan\": \"\xff\"}", "r.json"); },
        "r.json");
  }

  // ---------------------------------------------------------------- error types
  void optionChecksNameTheMember() {
    TrainOptions o;
    o.restarts = 0;
    try {
      o.check();
      QFAIL("restarts 0 accepted");
    } catch (const InvalidArgument& e) {
      QCOMPARE(QString::fromStdString(e.field()), QString("restarts"));
      QVERIFY2(std::string(e.what()).find("--") == std::string::npos, e.what());
    }
    TrainOptions l;
    l.thresholds.l2 = 2;
    expectError([&] { l.check(); }, "thresholds.l2");
    SynthOptions s;
    s.subjects = 0;
    expectError([&] { s.check(); }, "subjects", "1..999");
    TrackOptions t;
    t.every = 0;
    try {
      t.check();
      QFAIL("every 0 accepted");
    } catch (const InvalidArgument& e) {
      QCOMPARE(QString::fromStdString(e.field()), QString("every"));
    }
  }

  void dataFaultsAreDataErrors() {
    SyntheticLandmarkOptions so;
    so.subjects = 1;
    const auto results = syntheticLandmarkResults(so);
    TrainOptions o;
    o.restarts = 1;
    try {
      train(results, o);
      QFAIL("trained on one subject");
    } catch (const DataError& e) {
      QVERIFY2(std::string(e.what()).find("two subjects") != std::string::npos, e.what());
    }
    const Points2 same(68, Point2(5, 5));
    try {
      registerToReference(same, ibug::meanFace());
      QFAIL("68 identical points registered");
    } catch (const DataError&) {
    }
  }

  // ---------------------------------------------------------------- batches
  void utf8Validation() {
    QVERIFY(text::isValidUtf8("bs001_N_N_0 é ✓ 😀"));
    QVERIFY(!text::isValidUtf8("bs001_\xff"));
    QVERIFY(!text::isValidUtf8("\xc3"));          // truncated
    QVERIFY(!text::isValidUtf8("\xc0\xaf"));      // overlong
    QVERIFY(!text::isValidUtf8("\xed\xa0\x80"));  // surrogate
    QCOMPARE(detail::dumpJson(nlohmann::json("a\xff")), std::string("\"a\xEF\xBF\xBD\""));
  }

  void scanNameNotUtf8IsSkippedWithAReason() {
    TempDir tmp;
    fs::create_directories(tmp.path / "bs001");
    writeFileAtomic(tmp.path / "bs001" / "bs001_N_N_0.lm2", "x");
    writeFileAtomic(tmp.path / "bs001" / "bs001_N_N\xff_1.lm2", "x");
    const ScanListing l = listScans(tmp.path);
    QCOMPARE(l.scans.size(), std::size_t(1));
    QCOMPARE(l.skipped.size(), std::size_t(1));
    QCOMPARE(QString::fromStdString(l.skipped[0].reason), QString("file name is not valid UTF-8"));
    // The summary of such a run stays valid UTF-8 JSON.
    PrepSummary s;
    s.skipped = l.skipped;
    PrepItem bad;
    bad.scan = "bs001_N_N_0";
    bad.outcome = PrepItem::Outcome::Failed;
    bad.error = "x.lm3:3: label: unknown landmark label '\xff'";
    s.items.push_back(bad);
    const auto j = nlohmann::json::parse(serializePrepSummary(s));
    QCOMPARE(j["counts"]["failed"].get<int>(), 1);
  }

  void workFolderStateAfterCancel() {
    TempDir tmp;
    const WorkFolder work(tmp.path / "work");
    QVERIFY(work.state() == WorkState::Missing);
    ScanListing listing;
    for (const char* stem : {"bs001_N_N_0", "bs001_N_N_1", "bs001_E_HAPPY_0", "bs001_E_SAD_0"})
      listing.scans.push_back(fakeScan(tmp.path, stem));
    // Results of an earlier run for every scan.
    for (const auto& f : listing.scans) {
      ensureDirectory(work.scanFile(f.id).parent_path());
      writeFileAtomic(work.scanFile(f.id), "{}");
    }
    auto cancel = std::make_shared<std::atomic<bool>>(false);
    std::string stateSeenDuringTheRun;
    const Progress progress(
        [&](double, const std::string&) {
          stateSeenDuringTheRun = std::string(toString(work.state()));
          cancel->store(true);  // Ctrl-C after the first scan
        },
        cancel);
    const Preprocessor preprocessor;
    QVERIFY_THROWS_EXCEPTION(Cancelled,
                             preprocessDatabase(listing, work, preprocessor, {}, 1, progress));
    QCOMPARE(QString::fromStdString(stateSeenDuringTheRun), QString("running"));
    QVERIFY(work.state() == WorkState::Cancelled);
    const auto j = nlohmann::json::parse(readTextFile(work.summaryFile()));
    QCOMPARE(j["counts"]["not_run"].get<int>(), 3);
    for (const auto& f : listing.scans)
      QVERIFY2(!fs::exists(work.scanFile(f.id)), qPrintable(QString::fromStdString(f.id.stem())));
    // A finished run says so.
    const PrepSummary done = preprocessDatabase(listing, work, preprocessor, {}, 1);
    QCOMPARE(done.count(PrepItem::Outcome::Failed), 4);
    QVERIFY(work.state() == WorkState::Complete);
  }
};

QTEST_GUILESS_MAIN(TestRobust)
#include "test_robust.moc"
