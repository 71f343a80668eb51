// The one registration convention (docs/architecture.md): training registers scans to K0 in
// 3D through preprocessing, classification registers frames to the model's reference in 2D,
// both on MaskTopology::kStablePoints. On the same frame both must give the classifiers the
// same features.
#include <QtTest>
#include <cmath>

#include "persona/learn/components.h"
#include "persona/learn/features.h"
#include "persona/learn/model.h"
#include "persona/learn/pose.h"
#include "persona/mask/mask_topology.h"
#include "persona/prep/preprocessor.h"
#include "persona/synth/generator.h"

using namespace persona;

namespace {
// Tolerances, in mm of anchored displacement. The paths differ only in what a 3D fit can see
// and a 2D fit cannot: each synthetic scan has its own camera rotation (about 1° yaw and
// pitch, 1.5° roll), which a 3D fit removes and a 2D fit of the projection cannot, so points
// in front of or behind their anchor shift a little. Measured on these scans (seed 11): at
// most 0.20 mm on any element, and at most 4 % of the features' RMS where a class moves the
// component by more than 1 mm RMS.
constexpr double kMaxElement = 0.3;    // any single feature element, mm
constexpr double kMaxRelative = 0.06;  // RMS difference / RMS of the 3D features
// The registration by head pose (persona/learn/pose.h) on the same scans: its pose fit against
// K0, which is not this subject's face, finds about -5° of pitch on these frontal scans
// (measured: -3.3 to -6.7°), and frontalising by it moves feature elements by up to 0.67 mm
// (the left eye of UFAU_43: closed lids lifted with K0's open-lid depth) and by at most 10.3 % of
// the features' RMS (right eye of E_SURPRISE); the bounds below hold that.
constexpr double kMaxElementPose = 1.0;
constexpr double kMaxRelativePose = 0.13;

SynthOptions options() {
  SynthOptions o;
  o.subjects = 1;
  o.seed = 11;
  o.ptsNoise = 0.0;  // a perfect tracker: both paths see exactly the same 68 points
  o.missingLandmarkRate = 0.0;
  return o;
}

ScanInputs inputsOf(const SyntheticScan& s) {
  ScanInputs in;
  in.id = s.id;
  in.grid = s.grid;
  in.lm2 = s.lm2;
  in.lm3 = s.lm3.points;
  in.pts = s.pts;
  in.imageWidth = s.image.width;
  in.imageHeight = s.image.height;
  return in;
}

Points2 first68(const Points3& p) {
  Points2 out = xyOf(p);
  out.resize(ibug::kCount);
  return out;
}

double rms(const Eigen::VectorXd& v) { return std::sqrt(v.squaredNorm() / double(v.size())); }
}  // namespace

class TestRegistration : public QObject {
  Q_OBJECT

 private slots:
  void trainingAndClassificationGiveTheSameFeatures_data() {
    QTest::addColumn<QString>("scan");
    for (const char* s : {"bs000_E_HAPPY_0", "bs000_E_SURPRISE_0", "bs000_LFAU_27_0",
                          "bs000_LFAU_12L_0", "bs000_UFAU_2_0", "bs000_UFAU_43_0"})
      QTest::newRow(s) << QString(s);
  }

  void trainingAndClassificationGiveTheSameFeatures() {
    QFETCH(QString, scan);
    const SynthOptions o = options();
    const Preprocessor prep;
    const SyntheticScan neutralScan = generateScan(o, ScanId::parse("bs000_N_N_0"));
    const SyntheticScan exprScan = generateScan(o, ScanId::parse(scan.toStdString()));
    const ScanResult neutral = prep.run(inputsOf(neutralScan));
    const ScanResult expr = prep.run(inputsOf(exprScan));
    QVERIFY(neutral.status == ScanStatus::Accepted);
    QVERIFY(expr.status == ScanStatus::Accepted);

    // Training: x, y of the masks registered to K0 in 3D (what buildDataset reads).
    const Points2 trainExpr = first68(expr.maskRegistered);
    const Points2 trainNeutral = first68(neutral.maskRegistered);
    // Classification: the tracker's pixels registered in 2D to a reference in the mask frame
    // (a model's reference is the mean training neutral; here the subject's own neutral).
    const Points2& reference = trainNeutral;
    const Points2 frameExpr = toReferenceFrame(exprScan.pts, reference);
    const Points2 frameNeutral = toReferenceFrame(neutralScan.pts, reference);

    for (const Component& c : components()) {
      const Eigen::VectorXd f3 = componentFeatures(c, trainExpr, trainNeutral);
      const Eigen::VectorXd f2 = componentFeatures(c, frameExpr, frameNeutral);
      const double maxDiff = (f2 - f3).cwiseAbs().maxCoeff();
      const double relative = rms(f2 - f3) / std::max(rms(f3), 1e-9);
      qInfo("%s %-10s |f| rms %.2f mm, difference max %.3f mm, rms %.3f of |f|", qPrintable(scan),
            c.name.c_str(), rms(f3), maxDiff, relative);
      QVERIFY2(
          maxDiff < kMaxElement,
          qPrintable(QString("%1: element differs by %2 mm").arg(c.name.c_str()).arg(maxDiff)));
      // The relative bound only means something where the class moves the component.
      if (rms(f3) > 1.0)
        QVERIFY2(
            relative < kMaxRelative,
            qPrintable(QString("%1: relative difference %2").arg(c.name.c_str()).arg(relative)));
    }
  }

  void registrationByHeadPoseGivesTheSameFeatures_data() {
    trainingAndClassificationGiveTheSameFeatures_data();
  }

  void registrationByHeadPoseGivesTheSameFeatures() {
    // The 3D path (persona/learn/pose.h: pose by solvePnP on the stable points, frontalised,
    // then the same 2D similarity) on these near-frontal scans gives the training features
    // within tolerances stated above (the pose fit's bias): one convention, not a second one.
    QFETCH(QString, scan);
    const SynthOptions o = options();
    const Preprocessor prep;
    const SyntheticScan neutralScan = generateScan(o, ScanId::parse("bs000_N_N_0"));
    const SyntheticScan exprScan = generateScan(o, ScanId::parse(scan.toStdString()));
    const Points2 trainExpr = first68(prep.run(inputsOf(exprScan)).maskRegistered);
    const Points2 trainNeutral = first68(prep.run(inputsOf(neutralScan)).maskRegistered);
    auto register3D = [&](const SyntheticScan& s) {
      const auto pose =
          estimateHeadPose(s.pts, PinholeCamera::forImage(s.image.width, s.image.height, s.pts));
      if (!pose) qFatal("no pose for %s", s.id.stem().c_str());
      const Eigen::Vector3d ypr = pose->yawPitchRollDegrees();
      qInfo("%s: yaw %.1f pitch %.1f roll %.1f deg", s.id.stem().c_str(), ypr.x(), ypr.y(),
            ypr.z());
      return toReferenceFrame3D(s.pts, *pose, trainNeutral);
    };
    const Points2 frameExpr = register3D(exprScan);
    const Points2 frameNeutral = register3D(neutralScan);
    for (const Component& c : components()) {
      const Eigen::VectorXd f3 = componentFeatures(c, trainExpr, trainNeutral);
      const Eigen::VectorXd fp = componentFeatures(c, frameExpr, frameNeutral);
      const double maxDiff = (fp - f3).cwiseAbs().maxCoeff();
      const double relative = rms(fp - f3) / std::max(rms(f3), 1e-9);
      qInfo("%s %-10s |f| rms %.2f mm, 3D-path difference max %.3f mm, rms %.3f of |f|",
            qPrintable(scan), c.name.c_str(), rms(f3), maxDiff, relative);
      QVERIFY2(
          maxDiff < kMaxElementPose,
          qPrintable(QString("%1: element differs by %2 mm").arg(c.name.c_str()).arg(maxDiff)));
      if (rms(f3) > 1.0)
        QVERIFY2(
            relative < kMaxRelativePose,
            qPrintable(QString("%1: relative difference %2").arg(c.name.c_str()).arg(relative)));
    }
  }

  void aFrameRegisteredOnOtherPointsWouldNotMatch() {
    // The test can fail: registering the classification path on the mouth corners and chin
    // instead of the stable points moves a smile's mouth features by far more than the
    // tolerance, because those points move with the expression.
    const SynthOptions o = options();
    const Preprocessor prep;
    const SyntheticScan neutralScan = generateScan(o, ScanId::parse("bs000_N_N_0"));
    const SyntheticScan exprScan = generateScan(o, ScanId::parse("bs000_E_HAPPY_0"));
    const Points2 trainNeutral = first68(prep.run(inputsOf(neutralScan)).maskRegistered);
    const Points2 trainExpr = first68(prep.run(inputsOf(exprScan)).maskRegistered);
    auto registerOn = [&](const Points2& pixels, std::initializer_list<int> points) {
      Points2 from, to;
      for (int k : points) {
        from.push_back(flipImageY(pixels[k]));
        to.push_back(trainNeutral[k]);
      }
      const Similarity2 t = procrustes(from, to).to_from_from;
      Points2 out;
      for (const auto& p : pixels) out.push_back(t.apply(flipImageY(p)));
      return out;
    };
    const Component& mouth = component(ComponentId::Mouth);
    const Eigen::VectorXd f3 = componentFeatures(mouth, trainExpr, trainNeutral);
    const Eigen::VectorXd wrong = componentFeatures(mouth, registerOn(exprScan.pts, {48, 54, 8}),
                                                    registerOn(neutralScan.pts, {48, 54, 8}));
    const double off = (wrong - f3).cwiseAbs().maxCoeff();
    QVERIFY2(off > 3 * kMaxElement, qPrintable(QString("only %1 mm apart").arg(off)));
  }
};

QTEST_APPLESS_MAIN(TestRegistration)
#include "test_registration.moc"
