// The synthetic FACS scan generator: determinism, consistency of its files with its ground
// truth, and expressions that follow FACS.
#include <QtTest>
#include <cmath>

#include "persona/core/landmarks.h"
#include "persona/synth/generator.h"
#include "support/test_support.h"

using namespace persona;

namespace {
ScanId scan(int subject, const std::string& stem) {
  ScanId id = ScanId::parse("bs000_" + stem);
  id.subject = subject;
  return id;
}
SynthOptions options(std::uint64_t seed = 7) {
  SynthOptions o;
  o.seed = seed;
  o.subjects = 3;
  // These checks compare a scan's truth points with its neutral's and with the surface: the
  // per-scan head rotation (mm at the face, more than an AU moves a brow) and the depth
  // noise are left out; the framing stays the default.
  o.headRotation = 0;
  o.depthNoise = 0;
  return o;
}
// Nearest grid cell to scan-frame (x, y).
std::size_t cellAt(const BntGrid& g, double x, double y) {
  std::size_t best = 0;
  double bestD = 1e18;
  for (std::size_t i = 0; i < g.size(); ++i) {
    if (g.isHole(i)) continue;
    const double d = std::hypot(g.x[i] - x, g.y[i] - y);
    if (d < bestD) {
      bestD = d;
      best = i;
    }
  }
  return best;
}
double dist(const Point3& a, const Point3& b) { return (a - b).norm(); }
}  // namespace

class TestSynth : public QObject {
  Q_OBJECT
 private slots:
  void sameSeedSameScan_differentSeedDifferent() {
    const auto id = scan(1, "LFAU_12_0");
    const SyntheticScan a = generateScan(options(7), id);
    const SyntheticScan b = generateScan(options(7), id);
    const SyntheticScan c = generateScan(options(8), id);
    QCOMPARE(serializeBnt(a.grid), serializeBnt(b.grid));
    QVERIFY(a.image.rgb == b.image.rgb);
    QVERIFY(a.pts == b.pts);
    QVERIFY(serializeBnt(a.grid) != serializeBnt(c.grid));
    QVERIFY(a.pts != c.pts);
  }

  void gridImageAndLandmarksAgree() {
    const SyntheticScan s = generateScan(options(), scan(0, "N_N_0"));
    QVERIFY(s.grid.rows > 200 && s.grid.cols > 150);
    QCOMPARE(QString::fromStdString(s.grid.imageName), QString("bs000_N_N_0.png"));
    const double valid = static_cast<double>(s.grid.validCount()) / s.grid.size();
    QVERIFY2(valid > 0.4 && valid < 0.9, qPrintable(QString::number(valid)));
    int checked = 0;
    for (int i = 0; i < ibug::kCount; ++i) {
      const Point3& p = s.truthLandmarks[i];
      const std::size_t k = cellAt(s.grid, p.x(), p.y());
      if (std::hypot(s.grid.x[k] - p.x(), s.grid.y[k] - p.y()) > 0.7) continue;  // a hole there
      ++checked;
      // The landmark lies on the scanned surface…
      QVERIFY2(
          std::abs(s.grid.z[k] - p.z()) < 1.5,
          qPrintable(QString("iBUG %1: z %2 vs surface %3").arg(i).arg(p.z()).arg(s.grid.z[k])));
      // …and the cell's U, V point at the landmark's pixel in the photo.
      const Point2 uv(s.grid.u[k] * s.image.width, s.grid.v[k] * s.image.height);
      QVERIFY2(
          (uv - s.truthImage[i]).norm() < 3.0,
          qPrintable(
              QString("iBUG %1: UV pixel off by %2").arg(i).arg((uv - s.truthImage[i]).norm())));
    }
    QVERIFY(checked > 50);
    // The tracker's points are the truth plus noise of about --pts-noise px.
    double sum = 0;
    for (int i = 0; i < ibug::kCount; ++i) sum += (s.pts[i] - s.truthImage[i]).squaredNorm();
    const double rms = std::sqrt(sum / (2 * ibug::kCount));
    QVERIFY2(rms > 0.6 && rms < 1.5, qPrintable(QString::number(rms)));
    // The nose tip is the point nearest to the camera.
    const Point3& tip = s.truthLandmarks[ibug::kNoseTip];
    for (const auto& p : s.truthLandmarks) QVERIFY(p.z() <= tip.z() + 1e-9);
  }

  void scannerHoles() {
    const SyntheticScan closed = generateScan(options(), scan(0, "N_N_0"));
    const SyntheticScan open = generateScan(options(), scan(0, "LFAU_27_0"));
    auto holeAtMouthCentre = [](const SyntheticScan& s) {
      const Point3 c = 0.5 * (s.truthLandmarks[62] + s.truthLandmarks[66]);
      int holes = 0, total = 0;
      for (std::size_t i = 0; i < s.grid.size(); ++i) {
        const int r = static_cast<int>(i / s.grid.cols), col = static_cast<int>(i % s.grid.cols);
        const double x = -92.0 + col * 0.85, y = 106.0 - r * 0.85;
        if (std::hypot(x - c.x(), y - c.y()) < 2.0) {
          ++total;
          holes += s.grid.isHole(i) ? 1 : 0;
        }
      }
      return total ? static_cast<double>(holes) / total : -1.0;
    };
    QVERIFY(holeAtMouthCentre(open) > 0.9);    // the open mouth is not scanned
    QVERIFY(holeAtMouthCentre(closed) < 0.5);  // closed lips are
    QVERIFY(closed.grid.validCount() < closed.grid.size());
  }

  // Each row: class, an iBUG-based measure, and the sign its change from neutral must have.
  void expressionsFollowFacs_data() {
    QTest::addColumn<QString>("cls");
    QTest::addColumn<QString>("measure");
    QTest::addColumn<double>("minChange");
    QTest::newRow("12 corners up") << "LFAU_12_0"
                                   << "corner_y" << 3.0;
    QTest::newRow("12 corners out") << "LFAU_12_0"
                                    << "mouth_width" << 3.0;
    QTest::newRow("12L left only") << "LFAU_12L_0"
                                   << "corner_asymmetry" << 3.0;
    QTest::newRow("12R right only") << "LFAU_12R_0"
                                    << "corner_asymmetry" << -1e9;
    QTest::newRow("15 corners down") << "LFAU_15_0"
                                     << "corner_y_down" << 2.5;
    QTest::newRow("18 narrows") << "LFAU_18_0"
                                << "mouth_narrowing" << 5.0;
    QTest::newRow("18 protrudes") << "LFAU_18_0"
                                  << "lips_z" << 3.0;
    QTest::newRow("28 sucks in") << "LFAU_28_0"
                                 << "lips_z_back" << 3.0;
    QTest::newRow("34 puffs cheeks") << "LFAU_34_0"
                                     << "cheek_z" << 4.0;
    QTest::newRow("26 drops jaw") << "LFAU_26_0"
                                  << "jaw_drop" << 7.0;
    QTest::newRow("27 drops jaw more") << "LFAU_27_0"
                                       << "jaw_drop" << 16.0;
    QTest::newRow("1 inner brows up") << "UFAU_1_0"
                                      << "inner_brow_y" << 3.0;
    QTest::newRow("2 outer brows up") << "UFAU_2_0"
                                      << "outer_brow_y" << 3.0;
    QTest::newRow("4 brows down") << "UFAU_4_0"
                                  << "inner_brow_down" << 2.0;
    QTest::newRow("4 brows together") << "UFAU_4_0"
                                      << "brows_together" << 2.0;
    QTest::newRow("43 closes eyes") << "UFAU_43_0"
                                    << "eye_closing" << 5.0;
    QTest::newRow("surprise opens mouth") << "E_SURPRISE_0"
                                          << "jaw_drop" << 6.0;
  }
  void expressionsFollowFacs() {
    QFETCH(QString, cls);
    QFETCH(QString, measure);
    QFETCH(double, minChange);
    for (int subject = 0; subject < 3; ++subject) {
      const auto n = generateScan(options(), scan(subject, "N_N_0")).truthLandmarks;
      const auto e = generateScan(options(), scan(subject, cls.toStdString())).truthLandmarks;
      auto m = [&](const Points3& p) -> double {
        if (measure == "corner_y") return 0.5 * (p[48].y() + p[54].y());
        if (measure == "corner_y_down") return -0.5 * (p[48].y() + p[54].y());
        if (measure == "mouth_width") return p[54].x() - p[48].x();
        if (measure == "mouth_narrowing") return -(p[54].x() - p[48].x());
        if (measure == "corner_asymmetry") return p[54].y() - p[48].y();  // 54 = subject's left
        if (measure == "lips_z") return 0.5 * (p[51].z() + p[57].z());
        if (measure == "lips_z_back") return -0.5 * (p[51].z() + p[57].z());
        if (measure == "cheek_z") return 0.5 * (p[4].z() + p[12].z());
        if (measure == "jaw_drop") return -(p[8].y());
        if (measure == "inner_brow_y") return 0.5 * (p[21].y() + p[22].y());
        if (measure == "outer_brow_y") return 0.5 * (p[17].y() + p[26].y());
        if (measure == "inner_brow_down") return -0.5 * (p[21].y() + p[22].y());
        if (measure == "brows_together") return -(p[22].x() - p[21].x());
        if (measure == "eye_closing") return -((p[37].y() - p[41].y()) + (p[44].y() - p[46].y()));
        return std::nan("");
      };
      const double change = m(e) - m(n);
      if (cls == "LFAU_12R_0") {
        QVERIFY2(change < -3.0, qPrintable(QString("subject %1: %2").arg(subject).arg(change)));
        continue;
      }
      QVERIFY2(
          change > minChange,
          qPrintable(
              QString("subject %1 %2 %3: change %4").arg(subject).arg(cls, measure).arg(change)));
    }
  }

  void jawDrop27MoreThan26MoreThanNeutral() {
    for (int subject = 0; subject < 3; ++subject) {
      const double n = generateScan(options(), scan(subject, "N_N_0")).truthLandmarks[8].y();
      const double a26 = generateScan(options(), scan(subject, "LFAU_26_0")).truthLandmarks[8].y();
      const double a27 = generateScan(options(), scan(subject, "LFAU_27_0")).truthLandmarks[8].y();
      QVERIFY(n > a26 && a26 > a27);
    }
  }

  void subjectsDiffer() {
    const auto a = generateScan(options(), scan(0, "N_N_0")).truthLandmarks;
    const auto b = generateScan(options(), scan(1, "N_N_0")).truthLandmarks;
    double d = 0;
    for (int i = 0; i < ibug::kCount; ++i) d += dist(a[i], b[i]);
    QVERIFY(d / ibug::kCount > 1.0);
    // Two neutral replicas of one subject differ only a little.
    const auto c = generateScan(options(), scan(0, "N_N_1")).truthLandmarks;
    double r = 0;
    for (int i = 0; i < ibug::kCount; ++i) r += dist(a[i], c[i]);
    QVERIFY(r / ibug::kCount < d / ibug::kCount);
  }

  void excludedScansAreRenderedToo() {
    const SyntheticScan yaw = generateScan(options(), scan(0, "YR_R10_0"));
    const SyntheticScan n = generateScan(options(), scan(0, "N_N_0"));
    // A yaw to the right moves the nose tip sideways in x.
    QVERIFY(std::abs(yaw.truthLandmarks[30].x() - n.truthLandmarks[30].x()) > 3.0);
  }

  // The Bosphorus framing cuts the jaw line at the sides, as the real photos do, but keeps
  // the outer brow ends inside (real annotators mark them on every scan), also when the head
  // turns more than studies draw.
  void bosphorusFramingKeepsTheBrows() {
    SynthOptions o = options(11);
    o.crop = SynthCrop::Bosphorus;
    o.headRotation = 4;
    o.handNoise2D = 0;
    int jawOutside = 0, scans = 0;
    for (const char* stem : {"N_N_0", "E_SURPRISE_0", "E_HAPPY_0", "UFAU_2_0", "LFAU_27_0",
                             "E_FEAR_0", "UFAU_4_0", "LFAU_12_0"})
      for (int subject = 0; subject < 2; ++subject) {
        const SyntheticScan s = generateScan(o, scan(subject, stem));
        const double w = s.image.width;
        for (int b : {bosphorus::OuterLeftEyebrow, bosphorus::OuterRightEyebrow}) {
          QVERIFY(s.lm2[b].has_value());
          // 4 mm at the framing's ≥ 3 px per mm
          QVERIFY2(s.lm2[b]->x() > 12 && s.lm2[b]->x() < w - 12,
                   qPrintable(QString("%1 of subject %2: brow end at x %3")
                                  .arg(stem)
                                  .arg(subject)
                                  .arg(s.lm2[b]->x())));
        }
        for (int k : {0, 16}) jawOutside += s.truthImage[k].x() < 0 || s.truthImage[k].x() > w;
        scans += 2;
      }
    QVERIFY2(jawOutside > scans / 2, qPrintable(QString("%1 of %2").arg(jawOutside).arg(scans)));
  }

  void badOptions() {
    SynthOptions o;
    o.subjects = 0;
    // The engine names the member, never a CLI flag (the studio shows these messages).
    persona::test::expectError([&] { o.check(); }, "subjects: must be 1..999");
    o = SynthOptions{};
    o.ptsNoise = -1;
    persona::test::expectError([&] { o.check(); }, "ptsNoise");
  }
};

QTEST_APPLESS_MAIN(TestSynth)
#include "test_synth.moc"
