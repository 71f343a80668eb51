// A face's own neutral shape from its head turning (persona/learn/shape_from_motion.h,
// docs/method.md departure 24): the depth of a known face seen from several directions is
// recovered where K0's is wrong, a still head or too few frames give the prior back with the
// reason, frames that do not fit the rigid shape are left out; build and drive recover the
// actor's and the user's shapes from a turning synthetic performance, their masks take that
// depth, the Persona and keyframes files keep it, and frontal tracks keep their bytes.
#include <Eigen/Geometry>
#include <QtTest>
#include <cmath>
#include <nlohmann/json.hpp>
#include <random>

#include "common/parametric_model.h"
#include "persona/core/error.h"
#include "persona/geometry/procrustes.h"
#include "persona/learn/shape_from_motion.h"
#include "persona/mask/mask_depth.h"
#include "persona/mask/mask_topology.h"
#include "persona/persona/build.h"
#include "persona/persona/drive.h"
#include "persona/synth/performance.h"
#include "support/test_support.h"

using namespace persona;
using persona::test::expectError;

namespace {
constexpr double kDeg = M_PI / 180.0;

Points3 k0Face() {
  const Points3& k0 = MaskTopology::standard().neutral();
  return Points3(k0.begin(), k0.begin() + ibug::kCount);
}

// K0 with another depth: a deeper nose and a flatter, shifted brow and mouth region, as
// people differ (a few mm).
Points3 otherFace() {
  Points3 f = k0Face();
  for (int i = 0; i < ibug::kCount; ++i) {
    if (i >= 27 && i <= 35) f[i].z() += 3.0;                 // nose
    if (i >= 17 && i <= 26) f[i].z() -= 2.0;                 // brows
    if (i >= 48) f[i].z() += 1.5 + 0.02 * f[i].x();          // mouth, slanted
    if (i <= 16) f[i].z() -= 2.5 * std::abs(f[i].x()) / 70;  // jaw further back at the sides
  }
  return f;
}

// 'face' seen by a scaled orthographic camera (2.3 px/mm, image y down) turned by yaw and
// pitch (degrees), with Gaussian pixel noise.
Points2 view(const Points3& face, double yaw, double pitch, double noise, std::mt19937& rng) {
  const Eigen::Matrix3d r = (Eigen::AngleAxisd(pitch * kDeg, Eigen::Vector3d::UnitX()) *
                             Eigen::AngleAxisd(yaw * kDeg, Eigen::Vector3d::UnitY()))
                                .toRotationMatrix();
  std::normal_distribution<double> n(0.0, noise);
  Points2 out;
  for (const Point3& p : face) {
    const Eigen::Vector3d q = r * p;
    out.emplace_back(320 + 2.3 * q.x() + n(rng), 240 - 2.3 * q.y() + n(rng));
  }
  return out;
}

// 'face' moved onto K0 by the similarity on the six stable points, the frame a recovered
// shape is given in (and a performance's truth masks).
Points3 onK0(const Points3& face) {
  Points3 from, to;
  for (int i : MaskTopology::kStablePoints) {
    from.push_back(face[static_cast<std::size_t>(i)]);
    to.push_back(k0Face()[static_cast<std::size_t>(i)]);
  }
  const Similarity3 t = procrustes(from, to).to_from_from;
  Points3 out;
  for (const Point3& p : face) out.push_back(t.apply(p));
  return out;
}

double meanDepthError(const Points3& a, const Points3& b) {
  double s = 0;
  for (int i = 0; i < ibug::kCount; ++i) s += std::abs(a[i].z() - b[i].z());
  return s / ibug::kCount;
}

// A synthetic performance: neutral with one smile and one brow raise, the head turning by
// 'headMotion' degrees.
Track performance(int subject, double headMotion, std::vector<PerformanceFrame>* frames) {
  const char* script =
      R"({"duration": 16.0, "events": [)"
      R"({"class": "E_HAPPY", "onset": 3.0, "apex": 3.4, "offset": 5.0, "end": 5.4},)"
      R"({"class": "UFAU_1", "onset": 9.0, "apex": 9.4, "offset": 11.0, "end": 11.4}]})";
  PerformanceOptions o;
  o.subject = subject;
  o.seed = 5;
  o.headMotion = headMotion;
  SyntheticPerformer p(parsePerformanceScript(script, "script"), o);
  *frames = performFrames(p, 1);
  return performanceTrack(p, *frames, "");
}
}  // namespace

class TestShapeFromMotion : public QObject {
  Q_OBJECT
  Model model_;
  std::unique_ptr<FrameClassifier> fc_;

  BuildOptions buildOptions(ShapeSource shape) const {
    BuildOptions o;
    o.registration = Registration::Pose3D;
    o.shape = shape;
    o.trackPath = "actor.track.json";
    return o;
  }

 private slots:
  void initTestCase() {
    model_ = persona::test::parametricModel(persona::test::parametricScans(true));
    fc_ = std::make_unique<FrameClassifier>(model_);
  }

  void turningHeadGivesItsDepth() {
    const Points3 truth = onK0(otherFace());
    std::mt19937 rng(7);
    std::vector<Points2> frames;
    for (int f = 0; f < 200; ++f)
      frames.push_back(view(truth, 10 * std::sin(f * 0.07), 6 * std::sin(f * 0.11 + 1), 1.0, rng));
    const MotionShape m = shapeFromMotion(frames, k0Face());
    const double before = meanDepthError(k0Face(), truth), after = meanDepthError(m.points, truth);
    qInfo(
        "recovered %d, %d of %d frames, spread %.1f deg, rms %.2f px; depth error K0 %.2f mm, "
        "recovered %.2f mm",
        m.recovered, m.framesUsed, m.framesGiven, m.spreadDegrees, m.rms, before, after);
    QVERIFY(m.recovered && m.reason.empty());
    QVERIFY(before > 1.5);
    QVERIFY(after < 0.7 && after < 0.4 * before);
    QCOMPARE(m.framesUsed, 200);
    QVERIFY(m.spreadDegrees > 4.0 && m.spreadDegrees < 10.0);
    QVERIFY(m.rms > 1.2 && m.rms < 1.6);  // the noise: 1 px per coordinate, √2 px per point
    QVERIFY(m.depthChange > 1.0);
    // Fitted to half the frames, the depth predicts the other half better than K0's.
    qInfo("held-out reprojection %.3f px, %.3f px with K0's depth", m.heldOutRms,
          m.heldOutPriorDepthRms);
    QVERIFY(m.heldOutRms > 0 && m.heldOutRms < m.heldOutPriorDepthRms);
  }

  void stillHeadGivesThePriorBack() {
    std::mt19937 rng(8);
    std::vector<Points2> frames;
    for (int f = 0; f < 200; ++f) frames.push_back(view(otherFace(), 0, 0, 1.0, rng));
    const MotionShape m = shapeFromMotion(frames, k0Face());
    qInfo("%s", m.reason.c_str());
    QVERIFY(!m.recovered);
    QVERIFY(m.reason.find("the head turns by") != std::string::npos);
    QVERIFY(m.points == k0Face());
    QCOMPARE(m.depthChange, 0.0);
    QCOMPARE(m.framesUsed, 0);  // rejected by the quick look against the prior: nothing fitted
    // A head turning a little (yaw 4° amplitude, about 2.8° RMS) passes the quick look, is
    // fitted, and is still too little.
    std::vector<Points2> little;
    for (int f = 0; f < 200; ++f)
      little.push_back(view(otherFace(), 4 * std::sin(f * 0.07), 0, 1.0, rng));
    const MotionShape l = shapeFromMotion(little, k0Face());
    qInfo("a little: %s; %d frames used", l.reason.c_str(), l.framesUsed);
    QVERIFY(!l.recovered);
    QVERIFY(l.reason.find("the head turns by") != std::string::npos);
    QCOMPARE(l.framesUsed, 200);
    QVERIFY(l.spreadDegrees > 2.0 && l.spreadDegrees < 4.0);
  }

  void tooFewFramesOrABadPrior() {
    std::mt19937 rng(9);
    std::vector<Points2> frames;
    for (int f = 0; f < 5; ++f) frames.push_back(view(otherFace(), 4.0 * f - 8, 0, 0.5, rng));
    frames.push_back(Points2(10, Point2::Zero()));  // not 68 points: ignored
    const MotionShape m = shapeFromMotion(frames, k0Face());
    QVERIFY(!m.recovered);
    QCOMPARE(m.framesGiven, 5);
    QCOMPARE(m.reason, std::string("5 still frames, 20 needed"));
    expectError([&] { shapeFromMotion(frames, Points3(20, Point3::Zero())); },
                "the prior shape needs 68 finite iBUG points, got 20");
  }

  void framesOfAnotherShapeAreLeftOut() {
    // A fifth of the frames with the mouth wide open (12 mm): not the rigid neutral.
    const Points3 truth = onK0(otherFace());
    Points3 open = truth;
    for (int i = 56; i <= 59; ++i) open[i].y() -= 12.0;
    for (int i = 65; i <= 67; ++i) open[i].y() -= 12.0;
    for (int i = 5; i <= 11; ++i) open[i].y() -= 12.0;
    std::mt19937 rng(10);
    std::vector<Points2> frames;
    for (int f = 0; f < 200; ++f)
      frames.push_back(view(f % 5 == 0 ? open : truth, 10 * std::sin(f * 0.07),
                            6 * std::sin(f * 0.11 + 1), 1.0, rng));
    const MotionShape m = shapeFromMotion(frames, k0Face());
    qInfo("%d of %d frames used, depth error %.2f mm", m.framesUsed, m.framesGiven,
          meanDepthError(m.points, truth));
    QVERIFY(m.recovered);
    QCOMPARE(m.framesUsed, 160);
    QVERIFY(meanDepthError(m.points, truth) < 0.8);
  }

  void pointsOfASmallExpressionAreLeftOut() {
    // Whenever the head is turned furthest to one side (yaw above 8°: a fifth of the frames)
    // the mouth corners are pulled 2 mm apart and the lower lip 2.5 mm down, as an action the
    // classifier missed would while the person looks aside: eleven points of a few frames.
    // Fitted with every point, those frames bend the cameras too little for their RMS to
    // exceed 3× the median, all are kept, and because the change comes with one view it reads
    // as depth (the worst mouth point 3.9 mm off, measured before single points were left
    // out); with them left out, the frames' cameras fit the rest and the moved points stand
    // out, whether as points or, by the frames' RMS, as whole frames.
    const Points3 truth = onK0(otherFace());
    Points3 moved = truth;
    for (int i : {55, 56, 57, 58, 59, 64, 65, 66, 67}) moved[i].y() -= 2.5;
    moved[48].x() -= 2.0;
    moved[54].x() += 2.0;
    std::mt19937 rng(11);
    std::vector<Points2> frames;
    for (int f = 0; f < 240; ++f) {
      const double yaw = 10 * std::sin(f * 0.07);
      frames.push_back(view(yaw > 8.0 ? moved : truth, yaw, 6 * std::sin(f * 0.11 + 1), 0.5, rng));
    }
    const MotionShape m = shapeFromMotion(frames, k0Face());
    double mouth = 0, worst = 0;
    for (int i = 48; i < ibug::kCount; ++i) {
      const double e = std::abs(m.points[i].z() - truth[i].z());
      mouth += e / 20.0;
      worst = std::max(worst, e);
    }
    qInfo(
        "%d of %d frames used; depth error: all %.2f mm, mouth %.2f mm, worst mouth point %.2f mm",
        m.framesUsed, m.framesGiven, meanDepthError(m.points, truth), mouth, worst);
    QVERIFY(m.recovered);
    QVERIFY(meanDepthError(m.points, truth) < 0.4);
    QVERIFY(mouth < 0.4);
    QVERIFY(worst < 1.0);
  }

  void maskDepthOfK0IsK0() {
    // The rule the recovered shape's mask is made by reproduces K0 from K0's own points.
    const Points3 again = maskFromFace3D(k0Face());
    const Points3& k0 = MaskTopology::standard().neutral();
    QCOMPARE(again.size(), k0.size());
    double worst = 0;
    for (std::size_t v = 0; v < k0.size(); ++v) worst = std::max(worst, (again[v] - k0[v]).norm());
    qInfo("largest vertex difference %.2g mm", worst);
    QVERIFY(worst < 1e-3);
    expectError([] { maskFromFace3D(Points3(3, Point3::Zero())); }, "68 iBUG points, got 3");
  }

  void buildAndDriveTakeTheFacesOwnDepth() {
    std::vector<PerformanceFrame> actorFrames, userFrames;
    const Track actor = performance(3, 10.0, &actorFrames);
    const Track user = performance(6, 10.0, &userFrames);
    const BuildResult own = buildPersona(*fc_, actor, buildOptions(ShapeSource::Auto));
    const BuildResult k0 = buildPersona(*fc_, actor, buildOptions(ShapeSource::Standard));
    const Persona& p = own.persona;
    qInfo("actor: %d still frames, spread %.1f deg, depth change %.2f mm", p.shape.frames,
          p.shape.spreadDegrees, p.shape.depthChange);
    QVERIFY(p.shape.recovered && p.shape.note.empty());
    QVERIFY(p.shape.heldOutRms < p.shape.heldOutK0DepthRms);
    QVERIFY(!k0.persona.shape.recovered);
    QCOMPARE(p.registration, std::string("3d"));
    // The neutral mask's depth is the actor's, nearer its truth than K0's.
    const Points3& truth = actorFrames.front().mask;
    QCOMPARE(actorFrames.front().className, std::string("N"));
    const double ownError = meanDepthError(p.neutral.mask, truth);
    const double k0Error = meanDepthError(k0.persona.neutral.mask, truth);
    qInfo("neutral depth error: own shape %.2f mm, K0 %.2f mm", ownError, k0Error);
    QVERIFY(ownError < 0.6 * k0Error);
    // Every mask of an upper-face class carries the actor's neutral depth.
    const PersonaClass* brow = p.find("right_brow")->find("N");
    QVERIFY(brow);
    for (const auto& m : brow->masks)
      for (int v = 0; v < MaskTopology::standard().vertexCount(); ++v)
        QCOMPARE(m.vertices[v].z(), p.neutral.mask[v].z());

    // The file keeps the shape and the registration; a frontal-style 2D Persona has neither key.
    const Persona back = parsePersona(serializePersona(p), "p.json");
    QVERIFY(back.shape.recovered);
    QCOMPARE(back.shape.frames, p.shape.frames);
    QCOMPARE(back.shape.heldOutK0DepthRms, p.shape.heldOutK0DepthRms);
    QCOMPARE(back.registration, std::string("3d"));
    QCOMPARE(serializePersona(back), serializePersona(p));
    BuildOptions flat = buildOptions(ShapeSource::Auto);
    flat.registration = Registration::Image2D;
    std::vector<PerformanceFrame> still;
    const Track frontal = performance(3, 0.0, &still);
    const BuildResult f = buildPersona(*fc_, frontal, flat);
    QVERIFY(!f.persona.shape.recovered);
    QVERIFY(f.persona.shape.note.find("K0's depth, no shape from head motion: the head "
                                      "turns by") != std::string::npos);
    const auto j = nlohmann::json::parse(serializePersona(f.persona));
    QVERIFY(!j.contains("shape") && !j.contains("registration"));
    BuildOptions thesis = flat;  // the same frontal track with K0's depth by choice: same bytes
    thesis.shape = ShapeSource::Standard;
    QCOMPARE(serializePersona(buildPersona(*fc_, frontal, thesis).persona),
             serializePersona(f.persona));
    BuildOptions must = flat;
    must.shape = ShapeSource::Motion;
    expectError([&] { buildPersona(*fc_, frontal, must); }, "no shape from head motion");

    // Drive: the user's own shape gives K_U its depth, and the keyframes keep it.
    DriveOptions d;
    d.registration = Registration::Pose3D;
    d.shape = ShapeSource::Auto;
    const DriveResult r = drive(*fc_, p, user, d);
    QVERIFY(r.userShape.recovered);
    const DriveResult kb = parseKeyframes(serializeKeyframes(r), "k.json");
    QVERIFY(kb.userShape.recovered);
    QVERIFY(kb.registration == Registration::Pose3D);
    QCOMPARE(serializeKeyframes(kb), serializeKeyframes(r));
    QCOMPARE(r.neutral.mask[30].z(), r.userShape.points[30].z());
    // The same with bad values in the file: one clear error.
    auto bad = nlohmann::json::parse(serializePersona(p));
    bad["registration"] = "4d";
    expectError([&] { parsePersona(bad.dump(), "bad.json"); }, "must be '2d' or '3d'");
    bad = nlohmann::json::parse(serializePersona(p));
    bad["shape"]["points"].erase(0);
    expectError([&] { parsePersona(bad.dump(), "bad.json"); }, "shape.points");
  }
};

QTEST_APPLESS_MAIN(TestShapeFromMotion)
#include "test_shape_from_motion.moc"
