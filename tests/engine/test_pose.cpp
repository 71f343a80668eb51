// Head pose and 3D registration (persona/learn/pose.h) and neutral estimation
// (persona/persona/neutral.h): the pose of points projected from K0 is recovered, the identity
// pose gives exactly the 2D registration, a turned head's neutral mouth reads as N only when
// registered by its pose, and the auto neutral finds a held neutral or says there is none.
#include <QtTest>
#include <cmath>
#include <cstdio>

#include "common/parametric_model.h"
#include "persona/learn/pose.h"
#include "persona/learn/synthetic.h"
#include "persona/learn/training.h"
#include "persona/mask/mask_topology.h"
#include "persona/persona/classify_track.h"
#include "persona/persona/neutral.h"
#include "persona/prep/scan_result.h"
#include "persona/synth/performance.h"

using namespace persona;

namespace {
constexpr double kDeg = M_PI / 180.0;

// A face's 68 iBUG points (mask frame) seen at 'pose' by a 640×480 pinhole camera (focal 640),
// or by an orthographic one (2.35 px/mm, as the generator's photos).
Points2 projectFace(const Points3& face, const HeadRotation& pose, bool perspective) {
  Points2 out;
  for (int i = 0; i < ibug::kCount; ++i) {
    const Eigen::Vector3d x =
        pose.camera_from_head * Eigen::Vector3d(face[i].x(), -face[i].y(), -face[i].z()) +
        pose.translation;
    if (perspective)
      out.emplace_back(320 + 640 * x.x() / x.z(), 240 + 640 * x.y() / x.z());
    else
      out.emplace_back(320 + 2.35 * x.x(), 240 + 2.35 * x.y());
  }
  return out;
}

Points2 projectK0(const HeadRotation& pose, bool perspective = true) {
  return projectFace(MaskTopology::standard().neutral(), pose, perspective);
}

Points2 k0Reference() {
  Points2 r;
  for (int i = 0; i < ibug::kCount; ++i)
    r.emplace_back(MaskTopology::standard().neutral()[i].x(),
                   MaskTopology::standard().neutral()[i].y());
  return r;
}

double rms(const Points2& a, const Points2& b) {
  double s = 0;
  for (std::size_t i = 0; i < a.size(); ++i) s += (a[i] - b[i]).squaredNorm();
  return std::sqrt(s / double(a.size()));
}

const PinholeCamera kCamera{640, 320, 240};

// A performance: neutral until 'onset', then one event of 'className' held to the end.
std::vector<PerformanceFrame> perform(const std::string& className, double onset, double duration,
                                      double headMotion, Track* track) {
  char text[400];
  std::snprintf(text, sizeof text,
                R"({"duration": %.2f, "events": [{"class": "%s", "onset": %.2f, "apex": %.2f, )"
                R"("offset": %.2f, "end": %.2f}]})",
                duration, className.c_str(), onset, onset + 0.3, duration - 0.2, duration - 0.1);
  PerformanceOptions o;
  o.subject = 2;
  o.seed = 5;
  o.headMotion = headMotion;
  o.ptsNoise = 0.3;
  SyntheticPerformer p(parsePerformanceScript(text, "script"), o);
  std::vector<PerformanceFrame> frames = performFrames(p, 1);
  if (track) *track = performanceTrack(p, frames, "");
  return frames;
}
}  // namespace

class TestPose : public QObject {
  Q_OBJECT
  Model model_;
  std::unique_ptr<FrameClassifier> fc_;

 private slots:
  void initTestCase() {
    model_ = persona::test::parametricModel(persona::test::parametricScans(false));
    fc_ = std::make_unique<FrameClassifier>(model_);
  }

  void eulerAnglesRoundTrip() {
    const Eigen::Vector3d a(0.2, -0.35, 0.1);
    const HeadRotation h = HeadRotation::fromEulerXYZ(a);
    QVERIFY((h.eulerXYZ() - a).norm() < 1e-12);
    QCOMPARE(h.yawPitchRollDegrees().x(), a.y() / kDeg);
  }

  void poseOfProjectedK0IsRecovered() {
    for (const Eigen::Vector3d& deg :
         {Eigen::Vector3d(0, 0, 0), Eigen::Vector3d(10, 20, 5), Eigen::Vector3d(-8, -25, -10)}) {
      const HeadRotation truth = HeadRotation::fromEulerXYZ(deg * kDeg, {15, -10, 650});
      auto error = [&](const std::optional<HeadRotation>& got) {
        if (!got) qFatal("no pose");
        return (got->eulerXYZ() / kDeg - deg).cwiseAbs().maxCoeff();
      };
      // Each fit is exact on its own camera model; the orthographic one stays near on a
      // perspective view at 650 mm.
      const double ortho = error(estimateHeadPose(projectK0(truth, false), kCamera));
      const auto persp = estimateHeadPose(projectK0(truth), kCamera, nullptr, PoseFit::Perspective);
      const double perspective = error(persp);
      const double mixed = error(estimateHeadPose(projectK0(truth), kCamera));
      qInfo(
          "truth %+.0f %+.0f %+.0f deg: error orthographic %.4f, perspective %.4f, "
          "orthographic fit of a perspective view %.2f deg",
          deg.x(), deg.y(), deg.z(), ortho, perspective, mixed);
      QVERIFY(ortho < 0.01 && perspective < 0.5 && mixed < 3.0);
      // Seeded by the previous frame's pose, the solver lands on the same pose.
      const auto seeded =
          estimateHeadPose(projectK0(truth), kCamera, &*persp, PoseFit::Perspective);
      QVERIFY(seeded && (seeded->eulerXYZ() - persp->eulerXYZ()).norm() < 1e-4);
    }
    QVERIFY(!estimateHeadPose(Points2(10, Point2::Zero()), kCamera));
  }

  void anExpressionIsNotAHeadPitch() {
    // An upper-lip raise (AU 10: the upper lip 3 mm up and 1 mm forward, the nostril wings 1 mm
    // up) and a nose wrinkle (AU 9: the nostril wings 5 mm up, the nose tip and the point under
    // it 2.5 mm, the upper lip 2.5 mm) on K0 turned 10° and pitched 5°: the pose points keep the
    // head's pitch: the AU 10 moves none of them, the AU 9 moves two along the face. Fitted on
    // the six stable points instead (kPosePoints set to them), this test fails: the AU 10 reads
    // as 4.5° of pitch (docs/method.md, departure 25), which frontalising turns into a mouth
    // moved by millimetres.
    const Eigen::Vector3d deg(5, 10, 0);
    const HeadRotation truth = HeadRotation::fromEulerXYZ(deg * kDeg, {0, 0, 650});
    const Points3& k0 = MaskTopology::standard().neutral();
    Points3 au10(k0.begin(), k0.begin() + ibug::kCount), au9 = au10;
    for (int i : {50, 51, 52, 61, 62, 63}) au10[i] += Point3(0, 3, 1);
    for (int i : {49, 53}) au10[i] += Point3(0, 2, 0.8);
    for (int i : {31, 35}) au10[i].y() += 1;
    for (int i : {31, 35}) au9[i].y() += 5;
    for (int i : {32, 34}) au9[i].y() += 4;
    for (int i : {30, 33, 51}) au9[i].y() += 2.5;
    au9[29].y() += 0.7;
    for (const Points3* face : {&au10, &au9}) {
      const auto pose = estimateHeadPose(projectFace(*face, truth, false), kCamera);
      QVERIFY(pose);
      const Eigen::Vector3d error = pose->eulerXYZ() / kDeg - deg;
      qInfo("%s: pitch error %+.2f deg, yaw %+.2f, roll %+.2f", face == &au10 ? "AU 10" : "AU 9",
            error.x(), error.y(), error.z());
      QVERIFY(error.cwiseAbs().maxCoeff() < 1.0);
    }
  }

  void identityPoseIsThe2DRegistration() {
    // One convention: with the identity rotation the 3D path is the 2D path, exactly.
    const Points2 image = projectK0(HeadRotation::fromEulerXYZ({0.05, 0.1, 0.02}, {0, 0, 600}));
    const Points2 ref = model_.reference;
    QVERIFY(rms(toReferenceFrame3D(image, HeadRotation{}, ref), toReferenceFrame(image, ref)) <
            1e-9);
  }

  void frontalizingUndoesTheTurn() {
    // K0 turned by 20° yaw: registered by its pose it is K0 again (exactly under an
    // orthographic camera; up to the orthographic approximation of a perspective view at
    // 600 mm), registered in 2D it is not.
    const HeadRotation pose =
        HeadRotation::fromEulerXYZ(Eigen::Vector3d(5, 20, 3) * kDeg, {0, 0, 600});
    const Points2 ref = k0Reference();
    for (bool perspective : {false, true}) {
      const Points2 image = projectK0(pose, perspective);
      const double d3 = rms(toReferenceFrame3D(image, pose, ref), ref);
      const double d2 = rms(toReferenceFrame(image, ref), ref);
      qInfo("%s: RMS to K0: 3D %.3f mm, 2D %.3f mm", perspective ? "perspective" : "orthographic",
            d3, d2);
      QVERIFY(d3 < (perspective ? 1.5 : 1e-6));
      QVERIFY(d2 > 4 * d3 && d2 > 3.0);
    }
  }

  void turnedNeutralMouthIsNeutral() {
    // A neutral face with head motion of 20° amplitude: the most turned frame against the
    // most frontal one as the neutral.
    Track track;
    const auto frames = perform("LFAU_12", 40.0, 41.0, 20.0, &track);
    std::size_t frontal = 0, turned = 0;
    for (std::size_t i = 0; i < frames.size(); ++i) {
      if (frames[i].time > 39.0) break;
      if (frames[i].head.norm() < frames[frontal].head.norm()) frontal = i;
      if (std::abs(frames[i].head.x()) > std::abs(frames[turned].head.x())) turned = i;
    }
    qInfo("frontal frame %zu (yaw %.1f), turned frame %zu (yaw %.1f, pitch %.1f, roll %.1f)",
          frontal, frames[frontal].head.x(), turned, frames[turned].head.x(),
          frames[turned].head.y(), frames[turned].head.z());
    QVERIFY(std::abs(frames[turned].head.x()) >= 17.0);
    const FaceTrack& face = track.faces.front();
    const std::size_t mouth = 0;
    QCOMPARE(model_.components[mouth].component, std::string("mouth"));
    auto mouthClass = [&](Registration mode) {
      const RegisteredFace reg = registerFace(face, track.video, model_.reference, mode);
      std::vector<double> scores;
      fc_->componentScores(mouth, reg.points[turned], reg.points[frontal], scores);
      const Interpretation in = interpret(scores, model_.components[mouth].classes);
      return model_.components[mouth].classes[static_cast<std::size_t>(in.first)];
    };
    const std::string c3 = mouthClass(Registration::Pose3D);
    const std::string c2 = mouthClass(Registration::Image2D);
    qInfo("turned neutral mouth: 3D registration %s, 2D registration %s", c3.c_str(), c2.c_str());
    QCOMPARE(c3, std::string("N"));
    QVERIFY2(c2 != "N", "2D registration also reads the turned mouth as N: the test shows nothing");
  }

  void autoNeutralFindsTheHeldNeutral() {
    // Smiling from 0.3 s to 4.6 s, then neutral: the first second is not neutral, auto finds
    // the neutral end.
    char text[] =
        R"({"duration": 12.0, "events": [{"class": "E_HAPPY", "onset": 1.0, "apex": 1.3, )"
        R"("offset": 4.5, "end": 4.8}]})";
    PerformanceOptions o;
    o.subject = 4;
    o.seed = 5;
    SyntheticPerformer p(parsePerformanceScript(text, "script"), o);
    const auto frames = performFrames(p, 1);
    Track track = performanceTrack(p, frames, "");
    // Drop the neutral first second, as a video that starts mid-smile.
    FaceTrack& face = track.faces.front();
    for (auto& f : face.frames)
      if (f.time < 1.4) {
        f.success = false;
        f.points.clear();
      }
    const RegisteredFace reg =
        registerFace(face, track.video, model_.reference, Registration::Pose3D);
    const NeutralEstimate a = estimateNeutral(face, reg, NeutralChoice::parse("auto"));
    qInfo("auto: frames %d-%d, confidence %.2f, gap %.1f %%, motion %.2f %%", a.info.frames.front(),
          a.info.frames.back(), a.confidence, a.lipGap, a.motion);
    for (int f : a.info.frames)
      QCOMPARE(frames[static_cast<std::size_t>(f)].className, std::string("N"));
    QVERIFY(a.plausible && a.warning.empty());
    QVERIFY(a.confidence > 0.3);
    const NeutralEstimate first = estimateNeutral(face, reg, NeutralChoice::parse("first-second"));
    QVERIFY(!first.warning.empty() || first.spread > 0);
    QCOMPARE(frames[static_cast<std::size_t>(first.info.frames.front())].className,
             std::string("E_HAPPY"));
  }

  void autoNeutralPrefersAClosedMouth() {
    // Neutral for 3.5 s, then the jaw dropped and held to the end (8 s): the median shape is
    // the open mouth and both the neutral and the held jaw drop are calm, so nearest-the-median
    // alone takes an open window; the closed-mouth preference takes the neutral.
    Track track;
    const auto frames = perform("LFAU_26", 3.5, 12.0, 0.0, &track);
    const FaceTrack& face = track.faces.front();
    const RegisteredFace reg =
        registerFace(face, track.video, model_.reference, Registration::Pose3D);
    const NeutralEstimate a = estimateNeutral(face, reg, NeutralChoice::parse("auto"));
    qInfo("auto: frames %d-%d, gap %.1f %%, motion %.2f %%", a.info.frames.front(),
          a.info.frames.back(), a.lipGap, a.motion);
    for (int f : a.info.frames)
      QCOMPARE(frames[static_cast<std::size_t>(f)].className, std::string("N"));
    QVERIFY(a.plausible);
    AutoNeutralOptions any;
    any.closedQuantile = 1.0;  // every window a candidate
    const NeutralEstimate b = estimateNeutral(face, reg, NeutralChoice::parse("auto"), 5.0, any);
    qInfo("without the preference: frames %d-%d, gap %.1f %%", b.info.frames.front(),
          b.info.frames.back(), b.lipGap);
    QCOMPARE(frames[static_cast<std::size_t>(b.info.frames.front())].className,
             std::string("LFAU_26"));
    QVERIFY(b.lipGap > a.lipGap + 3.0);
  }

  void noPlausibleNeutralIsSaidAloud() {
    // The jaw dropped throughout (the neutral first second removed): a warning naming the face
    // and the frame used.
    Track track;
    perform("LFAU_26", 1.0, 6.0, 0.0, &track);
    FaceTrack& face = track.faces.front();
    face.id = 3;
    for (auto& f : face.frames)
      if (f.time < 1.5 || f.time > 5.7) {
        f.success = false;
        f.points.clear();
      }
    const RegisteredFace reg =
        registerFace(face, track.video, model_.reference, Registration::Pose3D);
    const NeutralEstimate a = estimateNeutral(face, reg, NeutralChoice::parse("auto"));
    qInfo("%s", a.warning.c_str());
    QVERIFY(!a.plausible);
    QVERIFY(a.warning.find("face 3 has no plausible neutral frame") != std::string::npos);
    const std::string used =
        "using frame " + std::to_string(a.info.frames[a.info.frames.size() / 2]);
    QVERIFY(a.warning.find(used) != std::string::npos);
    QVERIFY(a.confidence < 0.2);
  }

  void judgementFollowsItsDefinition() {
    // A hand-made classification of one face: frame k has the inner lips gap[k] % of the
    // eye-corner distance apart (the neutral's are closed) and the mouth class mouth[k]. The
    // figures below are worked out by hand from README "Judging on labelled frames".
    TrackClassification c;
    c.components = {"mouth", "right_brow", "left_brow", "right_eye", "left_eye"};
    c.classes = {{"N", "LFAU_26", "LFAU_12"},
                 {"N", "UFAU_1"},
                 {"N", "UFAU_1"},
                 {"N", "UFAU_43"},
                 {"N", "UFAU_43"}};
    Points2 neutral = model_.reference;
    for (int i : {61, 62, 63}) neutral[128 - i] = neutral[i];  // 67, 66, 65 onto 61, 62, 63
    const double eyes = (neutral[36] - neutral[45]).norm();
    ClassifiedFace face;
    face.neutral.info.points = neutral;
    const double gap[] = {10, 2, 6, 1, 0, 3, 0.2, 0.8, 5};
    const int mouth[] = {1, 0, 2, 0, 0, 1, 0, 0, 1};
    for (int k = 0; k < 9; ++k) {
      ClassifiedFrame f;
      f.index = k;
      f.tracked = k != 8;  // frame 8 labelled but not tracked
      f.registered = neutral;
      for (int i : {65, 66, 67}) f.registered[i].y() -= gap[k] * eyes / 100.0;
      f.components.resize(c.components.size());
      for (auto& comp : f.components) {
        comp.interpretation.first = 0;
        comp.interpretation.kind = Interpretation::Kind::Simple;
      }
      f.components[0].interpretation.first = mouth[k];
      if (k == 5) f.components[0].interpretation.kind = Interpretation::Kind::Unknown;
      face.frames.push_back(f);
    }
    c.faces.push_back(face);
    std::vector<FrameLabel> labels;
    const char* said[] = {"open", "closed", "open", "open", "closed",
                          "open", "closed", "open", "open"};
    for (int k = 0; k < 9; ++k)
      labels.push_back({k, 0, said[k], k < 2 ? "raised" : "", "", k < 5 ? "tune" : "test"});
    labels.push_back({3, 7, "open", "", "", "tune"});  // a face the track does not have
    const Judgement j = judgeClassification(c, labels);
    QCOMPARE(j.untracked, 2);
    QCOMPARE(j.rows.size(), std::size_t(6));
    const Agreement& tune = j.rows[0];
    const Agreement& test = j.rows[1];
    QCOMPARE(tune.attribute, std::string("mouth"));
    QCOMPARE(tune.split, std::string("tune"));
    // Tune: 3 of 5 open, so the constant guess is "open". The classifier is right on frames
    // 0 (LFAU_26), 1 and 4 (N, closed), wrong on 2 (LFAU_12 does not open) and 3 (N).
    QCOMPARE(tune.frames, 5);
    QCOMPARE(tune.classifier, 3);
    QCOMPARE(tune.constant, 3);
    QCOMPARE(tune.majority, std::string("open"));
    // Baseline: midpoint 0.5 (between gaps 0 and 1) and 4 (between 2 and 6) both agree on 4
    // tune frames; ties take the lowest.
    QCOMPARE(tune.baseline, 4);
    QVERIFY2(std::abs(tune.threshold - 0.5) < 1e-9, qPrintable(QString::number(tune.threshold)));
    // Test (frames 5-7): the same threshold and constant.
    QCOMPARE(test.frames, 3);
    QCOMPARE(test.classifier, 2);  // 5 LFAU_26 open (unknown, c1 decides), 6 N closed; 7 wrong
    QCOMPARE(test.baseline, 3);    // 3, 0.2, 0.8 against 0.5
    QCOMPARE(test.constant, 2);    // "open" is wrong on 6
    QCOMPARE(test.unknown, 1);
    QCOMPARE(test.threshold, tune.threshold);
    // Brows: both tune frames raised at the neutral's height, so the best threshold calls every
    // frame, one unit below the lowest tune value (not an infinite one).
    const Agreement& brows = j.rows[2];
    QCOMPARE(brows.attribute, std::string("brows"));
    QCOMPARE(brows.frames, 2);
    QCOMPARE(brows.baseline, 2);
    QCOMPARE(brows.classifier, 0);
    QVERIFY2(std::abs(brows.threshold + 1.0) < 1e-9, qPrintable(QString::number(brows.threshold)));
    // LFAU_12 counted as open as well: frame 2 becomes right.
    QCOMPARE(judgeClassification(c, labels, {"LFAU_12"}).rows[0].classifier, 4);
  }

  void classesWithLipsApartAreMeasuredOnTheScans() {
    // Inner lips 61-63 over 67-65, 'gap' % of the eye-corner distance apart.
    auto scan = [&](const std::string& cls, double gap, bool accepted = true) {
      ScanResult s;
      s.className = cls;
      s.status = accepted ? ScanStatus::Accepted : ScanStatus::Rejected;
      s.landmarksImage = model_.reference;
      for (int i : {61, 62, 63}) {
        s.landmarksImage[128 - i] = s.landmarksImage[i];
        s.landmarksImage[128 - i].y() +=
            gap / 100.0 * (s.landmarksImage[36] - s.landmarksImage[45]).norm();
      }
      return s;
    };
    std::vector<ScanResult> scans = {scan("N", 0.5),         scan("N", 1.5),
                                     scan("LFAU_10", 1.0),   scan("LFAU_10", 3.0),
                                     scan("LFAU_10", 4.0),   scan("LFAU_12", 1.2),
                                     scan("LFAU_12", 1.4),   scan("LFAU_16", 9.0, false),
                                     scan("CAU_A22A25", 6.0)};
    // LFAU_10: median 3.0 > 1.5 (the most open neutral); LFAU_12's 1.4 is not; the rejected
    // LFAU_16 and the class outside the table are not counted.
    const std::vector<std::string> want = {"LFAU_10"};
    QCOMPARE(classesWithLipsApart(scans), want);
    scans.erase(scans.begin(), scans.begin() + 2);
    QVERIFY(classesWithLipsApart(scans).empty());  // no neutral scans
  }

  void mouthAndBrowCallsFollowTheActionUnits() {
    QVERIFY(classOpensMouth("LFAU_26") && classOpensMouth("E_SURPRISE/N") &&
            !classOpensMouth("LFAU_12") && !classOpensMouth("N"));
    QVERIFY(classRaisesBrows("UFAU_1") && classRaisesBrows("E_FEAR") &&
            !classRaisesBrows("UFAU_4"));
    QVERIFY(classClosesEyes("UFAU_43") && !classClosesEyes("UFAU_44") && !classClosesEyes(""));
  }
};

QTEST_APPLESS_MAIN(TestPose)
#include "test_pose.moc"
