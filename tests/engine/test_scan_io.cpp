// Bosphorus readers: hand-made files with known values, round trips, and bad input.
#include <QtTest>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <set>

#include "persona/core/error.h"
#include "persona/core/files.h"
#include "persona/core/pts.h"
#include "persona/scan/bosphorus.h"
#include "support/test_support.h"

using namespace persona;
using persona::test::expectError;
using persona::test::TempDir;

namespace {
template <typename T>
void put(std::string& s, T v) {
  s.append(reinterpret_cast<const char*>(&v), sizeof v);
}
// A 2x3 .bnt written byte by byte as docs/formats.md describes (rows bottom-to-top).
std::string handMadeBnt() {
  std::string b;
  put<std::uint16_t>(b, 2);
  put<std::uint16_t>(b, 3);
  put<double>(b, -1e9);
  const std::string name = "bs042_N_N_0.png";
  put<std::uint16_t>(b, static_cast<std::uint16_t>(name.size()));
  b += name;
  put<std::uint32_t>(b, 2 * 3 * 5);
  // plane p, file row fr (0 = bottom), col c: value 1000*p + 10*fr + c; one hole at the
  // bottom-left cell (file row 0, col 0) in X, Y, Z.
  for (int p = 0; p < 5; ++p)
    for (int fr = 0; fr < 2; ++fr)
      for (int c = 0; c < 3; ++c) {
        double v = 1000.0 * p + 10.0 * fr + c;
        if (p < 3 && fr == 0 && c == 0) v = -1e9;
        if (p >= 3) v = (10.0 * fr + c) / 100.0;
        put<double>(b, v);
      }
  return b;
}
const char* kLm2 =
    "# 2D Landmark File\n\n3 landmarks\n\nLabels:\nNose tip\nOuter left eyebrow\nChin middle\n\n"
    "2D Image coordinates:\n512.5 700.25\n300 400\n515 1100\n";
const char* kLm3Info =
    "# 3D Landmark File\n*Landmarks were corrected\nby hand\n\n2 landmarks:\nNose tip\n"
    "1.5 -2.25 80\nLower lip inner middle\n0 -40.5 62.125\n";
}  // namespace

class TestScanIo : public QObject {
  Q_OBJECT
 private slots:
  void handMadeBntReadsKnownValues() {
    const BntGrid g = parseBnt(handMadeBnt(), "hand.bnt");
    QCOMPARE(g.rows, 2);
    QCOMPARE(g.cols, 3);
    QCOMPARE(g.zmin, -1e9);
    QCOMPARE(QString::fromStdString(g.imageName), QString("bs042_N_N_0.png"));
    // Memory row 0 is the top: it is file row 1.
    QCOMPARE(g.x[g.index(0, 2)], 12.0);
    QCOMPARE(g.y[g.index(0, 1)], 1011.0);
    QCOMPARE(g.z[g.index(1, 2)], 2002.0);
    QVERIFY(g.isHole(g.index(1, 0)));
    QVERIFY(!g.isHole(g.index(0, 0)));
    QCOMPARE(g.u[g.index(1, 1)], 0.01);
    QCOMPARE(g.v[g.index(0, 0)], 0.10);
    QCOMPARE(g.validCount(), std::size_t(5));
  }
  void bntRoundTripsByteForByte() {
    const std::string bytes = handMadeBnt();
    QCOMPARE(serializeBnt(parseBnt(bytes, "hand.bnt")), bytes);
    TempDir dir;
    const auto file = dir.path / "x.bnt";
    BntGrid g = parseBnt(bytes, "hand.bnt");
    g.z[g.index(0, 1)] = 123.456;
    writeBnt(file, g);
    const BntGrid back = readBnt(file);
    QCOMPARE(back.z, g.z);
    QCOMPARE(back.u, g.u);
    QCOMPARE(std::filesystem::file_size(file), std::uintmax_t(18 + g.imageName.size() + 40 * 6));
  }
  void badBnt_data() {
    QTest::addColumn<int>("kind");
    QTest::addColumn<QString>("message");
    QTest::newRow("truncated data") << 0 << "truncated";
    QTest::newRow("truncated header") << 1 << "truncated";
    QTest::newRow("N mismatch") << 2 << "N = 31";
    QTest::newRow("NaN coordinate") << 3 << "NaN Y";
    QTest::newRow("trailing bytes") << 4 << "after the last plane";
    QTest::newRow("empty grid") << 5 << "empty grid";
  }
  void badBnt() {
    QFETCH(int, kind);
    QFETCH(QString, message);
    std::string b = handMadeBnt();
    const std::size_t header = 18 + std::string("bs042_N_N_0.png").size();
    switch (kind) {
      case 0:
        b.resize(b.size() - 12);
        break;
      case 1:
        b.resize(7);
        break;
      case 2: {
        const std::uint32_t n = 31;
        std::memcpy(&b[header - 4], &n, 4);
        break;
      }
      case 3: {
        const double nan = std::nan("");
        std::memcpy(&b[header + 8 * 6 + 8 * 4], &nan, 8);
        break;
      }
      case 4:
        b += "xx";
        break;
      case 5: {
        const std::uint16_t z = 0;
        std::memcpy(&b[0], &z, 2);
        break;
      }
    }
    TempDir dir;
    const auto file = dir.path / "bs001_N_N_0.bnt";
    writeFileAtomic(file, b);
    expectError([&] { readBnt(file); }, message, QString::fromStdString(file.string()));
  }
  void lm2WithFewerLandmarks() {
    const Bosphorus2 lm = parseLm2(kLm2, "a.lm2");
    QVERIFY(lm[bosphorus::NoseTip].has_value());
    QCOMPARE(lm[bosphorus::NoseTip]->x(), 512.5);
    QCOMPARE(lm[bosphorus::OuterLeftEyebrow]->y(), 400.0);
    QCOMPARE(lm[bosphorus::ChinMiddle]->y(), 1100.0);
    QVERIFY(!lm[bosphorus::LeftMouthCorner].has_value());
    QCOMPARE(parseLm2(formatLm2(lm), "b.lm2"), lm);
  }
  void lm3InfoVariant() {
    const Lm3File lm = parseLm3(kLm3Info, "a.lm3");
    QCOMPARE(QString::fromStdString(lm.info), QString("Landmarks were corrected\nby hand"));
    QCOMPARE(lm.points[bosphorus::NoseTip]->z(), 80.0);
    QCOMPARE(lm.points[bosphorus::LowerLipInnerMiddle]->z(), 62.125);
    const Lm3File back = parseLm3(formatLm3(lm), "b.lm3");
    QCOMPARE(back.points, lm.points);
    QCOMPARE(back.info, lm.info);
  }
  void badLandmarkFiles_data() {
    QTest::addColumn<QString>("text");
    QTest::addColumn<QString>("message");
    QTest::newRow("unknown label")
        << "# 2D Landmark File\n\n1 landmarks\n\nLabels:\nLeft ear\n\n2D Image coordinates:\n1 2\n"
        << "a.lm:6: label: unknown landmark label 'Left ear'";
    QTest::newRow("text in number") << "# 2D Landmark File\n\n1 landmarks\n\nLabels:\nNose "
                                       "tip\n\n2D Image coordinates:\n1 abc\n"
                                    << "a.lm:9: Nose tip: not a number: 'abc'";
    QTest::newRow("truncated") << "# 2D Landmark File\n\n2 landmarks\n\nLabels:\nNose tip\nChin "
                                  "middle\n\n2D Image coordinates:\n1 2\n"
                               << "truncated: expected coordinates";
    QTest::newRow("not a landmark file") << "hello\n"
                                         << "expected '# 2D Landmark File'";
  }
  void badLandmarkFiles() {
    QFETCH(QString, text);
    QFETCH(QString, message);
    expectError([&] { parseLm2(text.toStdString(), "a.lm"); }, message);
  }
  void scanNames_data() {
    QTest::addColumn<QString>("stem");
    QTest::addColumn<int>("subject");
    QTest::addColumn<QString>("className");
    QTest::addColumn<bool>("excluded");
    QTest::newRow("neutral") << "bs000_N_N_0" << 0 << "N" << false;
    QTest::newRow("lfau") << "bs104_LFAU_12LW_0" << 104 << "LFAU_12LW" << false;
    QTest::newRow("emotion") << "bs017_E_SURPRISE_1" << 17 << "E_SURPRISE" << false;
    QTest::newRow("cau") << "bs003_CAU_A26A12lw_0" << 3 << "CAU_A26A12lw" << false;
    QTest::newRow("yaw") << "bs003_YR_R10_0" << 3 << "YR_R10" << true;
    QTest::newRow("occlusion") << "bs003_O_GLASSES_0" << 3 << "O_GLASSES" << true;
  }
  void scanNames() {
    QFETCH(QString, stem);
    QFETCH(int, subject);
    QFETCH(QString, className);
    QFETCH(bool, excluded);
    const ScanId id = ScanId::parse(stem.toStdString());
    QCOMPARE(id.subject, subject);
    QCOMPARE(QString::fromStdString(id.className()), className);
    QCOMPARE(isExcluded(id.category), excluded);
    QCOMPARE(QString::fromStdString(id.stem()), stem);
  }
  void badScanNames() {
    expectError([] { ScanId::parse("bs000_XX_N_0"); }, "unknown category 'XX'");
    expectError([] { ScanId::parse("face_N_N_0"); }, "does not start with bsNNN");
    expectError([] { ScanId::parse("bs000_N_N"); }, "not bsNNN_CATEGORY_CODE_k");
  }
  void listingSkipsExcludedCategories() {
    TempDir dir;
    std::filesystem::create_directories(dir.path / "bs000");
    for (const char* f : {"bs000/bs000_N_N_0.bnt", "bs000/bs000_N_N_0.lm2", "bs000/bs000_N_N_0.pts",
                          "bs000/bs000_YR_R10_0.bnt", "bs000/bs000_O_EYE_0.png",
                          "bs000/bsXYZ_N_N_0.bnt", "bs000/notes.txt"})
      writeFileAtomic(dir.path / f, "x");
    const ScanListing l = listScans(dir.path);
    QCOMPARE(l.scans.size(), std::size_t(1));
    QCOMPARE(QString::fromStdString(l.scans[0].id.stem()), QString("bs000_N_N_0"));
    QVERIFY(!l.scans[0].lm2.empty());
    QVERIFY(!l.scans[0].pts.empty());
    QVERIFY(l.scans[0].lm3.empty());
    QCOMPARE(l.skipped.size(), std::size_t(3));
    std::set<std::string> reasons;
    for (const auto& s : l.skipped) reasons.insert(s.stem + ": " + s.reason);
    QVERIFY(reasons.count("bs000_YR_R10_0: excluded category: head rotation (yaw)"));
    QVERIFY(reasons.count("bs000_O_EYE_0: excluded category: occlusion"));
    QVERIFY(reasons.count("bsXYZ_N_N_0: file name does not follow bsNNN_CATEGORY_CODE_k"));
  }
  void ptsFiles() {
    std::string text = "version: 1\nn_points: 68\n{\n";
    for (int i = 0; i < 68; ++i) text += std::to_string(i) + ".5 " + std::to_string(2 * i) + "\n";
    text += "}\n";
    const Points2 p = parsePts(text, "a.pts");
    QCOMPARE(p.size(), std::size_t(68));
    QCOMPARE(p[67].x(), 67.5);
    QCOMPARE(parsePts(formatPts(p), "b.pts"), p);
    std::string short67 = "version: 1\nn_points: 67\n{\n";
    for (int i = 0; i < 67; ++i) short67 += "1 2\n";
    short67 += "}\n";
    expectError([&] { parsePts(short67, "s.pts"); }, "s.pts: n_points: has 67 points, expected 68");
    expectError([&] { parsePts("version: 1\nn_points: 1\n{\nnan 2\n}\n", "n.pts", 1); },
                "n.pts:4: point 0: coordinate is not finite");
    expectError([&] { parsePts("version: 1\nn_points: 2\n{\n1 2\n", "t.pts", 2); }, "missing '}'");
  }
};

QTEST_APPLESS_MAIN(TestScanIo)
#include "test_scan_io.moc"
