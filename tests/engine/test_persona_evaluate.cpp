// persona evaluate's engine: MHD(K_U, K_A), MHD(K_P, K_A) and their ratio per class and
// overall, recognition accuracy, coverage and class switches on constructed drive results
// and truth files; the truth file reader against its writer; bad pairs of truth files.
#include <QtTest>
#include <nlohmann/json.hpp>

#include "persona/core/error.h"
#include "persona/geometry/hausdorff.h"
#include "persona/mask/mask_topology.h"
#include "persona/persona/build.h"
#include "persona/persona/evaluate.h"
#include "persona/synth/performance.h"
#include "support/test_support.h"

using namespace persona;
using persona::test::expectError;

namespace {
Points3 shifted(const Points3& p, const Eigen::Vector3d& d) {
  Points3 out = p;
  for (auto& v : out) v += d;
  return out;
}

PerformanceTruth truth(const std::string& file, const std::vector<Points3>& masks,
                       const std::vector<std::string>& classes) {
  PerformanceTruth t;
  t.file = file;
  t.fps = 25;
  t.events.push_back({"LFAU_12", "LFAU_12", 1.0, 1.3, 2.1, 2.4});
  for (std::size_t i = 0; i < masks.size(); ++i)
    t.frames.push_back({static_cast<int>(i), i / 25.0, classes[i], masks[i], {}});
  return t;
}

DrivenComponent mouth(const std::string& label, const std::string& matched, const Points3& kp,
                      const Points3& ku) {
  DrivenComponent c;
  c.component = "mouth";
  c.kind = label.empty() ? Interpretation::Kind::Unknown
                         : (label.find('/') != std::string::npos ? Interpretation::Kind::Composite
                                                                 : Interpretation::Kind::Simple);
  c.label = label;
  c.matchedClass = matched;
  c.maskIndex = matched.empty() ? -1 : 0;
  c.mask = kp;
  c.userMask = ku;
  return c;
}

DrivenFrame frame(int i, DrivenComponent c) {
  DrivenFrame f;
  f.index = i;
  f.time = i / 25.0;
  f.tracked = true;
  f.components.push_back(std::move(c));
  return f;
}

Points3 select(const Points3& m, const std::vector<int>& vs) {
  Points3 out;
  for (int v : vs) out.push_back(m[static_cast<std::size_t>(v)]);
  return out;
}
}  // namespace

class TestPersonaEvaluate : public QObject {
  Q_OBJECT
  Points3 k0_ = MaskTopology::standard().neutral();

  // Actor masks: K0 with the lips moved a little more each frame.
  std::vector<Points3> actorMasks() const {
    std::vector<Points3> out;
    for (int f = 0; f < 4; ++f) {
      Points3 m = k0_;
      for (int v = 48; v < 68; ++v) m[static_cast<std::size_t>(v)].y() += 0.5 * f;
      out.push_back(m);
    }
    return out;
  }

  // Four frames of the mouth: K_P = K_A (ratio 0), K_P = K_U (ratio 1), K_P = K_A except a
  // vertex outside the mouth's vertices (ratio 0: only the component's vertices count),
  // unknown (no mask).
  DriveResult constructed(const std::vector<Points3>& ka) const {
    DriveResult r;
    r.trackPath = "user.json";
    r.components = {"mouth"};
    const Eigen::Vector3d d(1.5, -0.5, 0.25);
    r.frames.push_back(frame(0, mouth("LFAU_12", "LFAU_12", ka[0], shifted(ka[0], d))));
    const Points3 ku1 = shifted(ka[1], 2 * d);
    r.frames.push_back(frame(1, mouth("LFAU_12/LFAU_25", "LFAU_25", ku1, ku1)));
    Points3 kp2 = ka[2];
    kp2[17].x() += 40.0;  // a brow point: not one of the mouth's vertices
    r.frames.push_back(frame(2, mouth("LFAU_25", "LFAU_12", kp2, shifted(ka[2], d))));
    r.frames.push_back(frame(3, mouth("", "", {}, {})));
    return r;
  }

 private slots:
  void ratiosOnConstructedMasks() {
    const auto ka = actorMasks();
    const std::vector<std::string> cls = {"LFAU_12", "LFAU_12", "LFAU_12", "N"};
    const PerformanceTruth actor = truth("actor.truth.json", ka, cls);
    const PerformanceTruth user = truth("user.truth.json", ka, cls);
    const DriveResult dr = constructed(ka);
    const EvaluationResult e = evaluate(dr, FaceShape{}, user, actor, ClassMapping::Region);

    QCOMPARE(e.rows.size(), std::size_t{4});
    QCOMPARE(e.rows[0].ratio, 0.0);
    QVERIFY(e.rows[0].mhdUser > 0.1);
    QCOMPARE(e.rows[1].ratio, 1.0);
    QCOMPARE(e.rows[2].ratio, 0.0);  // the brow vertex moved by 40 mm does not count
    QCOMPARE(e.rows[2].mhdPersona, 0.0);
    QVERIFY(!e.rows[3].matched);
    QVERIFY(!e.rows[3].hasRatio);

    // The user distances are the symmetric MHD over the mouth's vertices.
    const auto vs = componentVertices(*findComponent("mouth"));
    const double m0 =
        modifiedHausdorff(select(dr.frames[0].components[0].userMask, vs), select(ka[0], vs));
    const double m1 =
        modifiedHausdorff(select(dr.frames[1].components[0].userMask, vs), select(ka[1], vs));
    const double m2 =
        modifiedHausdorff(select(dr.frames[2].components[0].userMask, vs), select(ka[2], vs));
    QVERIFY(std::abs(e.rows[0].mhdUser - m0) < 1e-12);
    QVERIFY(std::abs(m1 - m0) > 0.1);  // frame 1's user is twice as far: the means differ

    // Per class: LFAU_12 has the three paired frames; N has frame 3 (unknown, no mask).
    QCOMPARE(e.classes.size(), std::size_t{2});
    const EvaluationClass& smile = e.classes[0];
    QCOMPARE(QString::fromStdString(smile.label), QString("LFAU_12"));
    QCOMPARE(smile.stats.frames, 3);
    QCOMPARE(smile.stats.paired, 3);
    QCOMPARE(smile.stats.correct, 2);  // c1 of "LFAU_12/LFAU_25" counts; LFAU_25 does not
    QVERIFY(std::abs(smile.stats.meanRatio - 1.0 / 3.0) < 1e-12);
    QVERIFY(std::abs(smile.stats.ratioOfMeans - m1 / (m0 + m1 + m2)) < 1e-12);
    QVERIFY(std::abs(smile.stats.meanUser - (m0 + m1 + m2) / 3) < 1e-12);
    QCOMPARE(QString::fromStdString(e.classes[1].label), QString("N"));
    QCOMPARE(e.classes[1].stats.frames, 1);
    QCOMPARE(e.classes[1].stats.correct, 0);
    QCOMPARE(e.classes[1].stats.paired, 0);

    // The example of a class is its paired frame of median ratio: ratios 0 (frame 0), 1 (1),
    // 0 (2) sort to frames 0, 2, 1, so frame 2, with the three masks' mouth vertices.
    QCOMPARE(smile.example.frame, 2);
    QCOMPARE(smile.example.ratio, 0.0);
    QVERIFY(smile.example.actor == select(ka[2], vs));
    QVERIFY(smile.example.persona == select(ka[2], vs));  // the moved brow vertex is not one
    QVERIFY(smile.example.user == select(dr.frames[2].components[0].userMask, vs));
    QCOMPARE(e.classes[1].example.frame, -1);  // N: no paired frame

    QCOMPARE(e.overall.frames, 4);
    QCOMPARE(e.overall.correct, 2);
    QCOMPARE(e.overall.paired, 3);
    QCOMPARE(e.tracked, 4);
    QCOMPARE(e.keyframes, 3);
    QCOMPARE(e.keyframeCoverage(), 0.75);
    QCOMPARE(e.components[0].coverage(), 0.75);
    QCOMPARE(e.classSwitches, 2);  // LFAU_12 → LFAU_25 → LFAU_12
    QVERIFY(e.goalMet());          // 1/3 overall, no class with 10 paired frames

    // K_P = K_U everywhere: every ratio 1, the goal is not met.
    DriveResult same = dr;
    for (auto& f : same.frames) f.components[0].mask = f.components[0].userMask;
    const EvaluationResult e1 = evaluate(same, FaceShape{}, user, actor, ClassMapping::Region);
    QCOMPARE(e1.overall.meanRatio, 1.0);
    QCOMPARE(e1.overall.ratioOfMeans, 1.0);
    QVERIFY(!e1.goalMet());

    // An upper-face truth class counts as N for the mouth (the components' class table).
    PerformanceTruth upper = user;
    upper.frames[0].className = "UFAU_1";
    const EvaluationResult e2 = evaluate(dr, FaceShape{}, upper, actor, ClassMapping::Region);
    QCOMPARE(QString::fromStdString(e2.rows[0].truthClass), QString("N"));
  }

  void jsonAndHtml() {
    const auto ka = actorMasks();
    const std::vector<std::string> cls = {"LFAU_12", "LFAU_12", "LFAU_12", "N"};
    // The actor's depth recovered from its head turning, the user's K0's, 3D registration.
    FaceShape actorShape;
    actorShape.recovered = true;
    actorShape.points.assign(68, Eigen::Vector3d::Zero());
    actorShape.frames = 31;
    actorShape.spreadDegrees = 6.3;
    DriveResult dr = constructed(ka);
    dr.registration = Registration::Pose3D;
    const EvaluationResult e = evaluate(dr, actorShape, truth("u.json", ka, cls),
                                        truth("a.json", ka, cls), ClassMapping::Region);
    const auto j = nlohmann::json::parse(evaluationJson(e));
    // Where both sides' neutral depth came from, which both distances depend on.
    QCOMPARE(QString::fromStdString(j["registration"].get<std::string>()), QString("3d"));
    QCOMPARE(j["actor_shape"]["frames"].get<int>(), 31);
    QVERIFY(!j["actor_shape"].contains("points"));
    QCOMPARE(QString::fromStdString(j["user_shape"].dump()), QString(R"({"source":"standard"})"));
    QCOMPARE(QString::fromStdString(j["format"].get<std::string>()), QString("persona-evaluation"));
    QCOMPARE(QString::fromStdString(j["headline"].get<std::string>()), QString("mean_ratio"));
    QCOMPARE(j["overall"]["mean_ratio"].get<double>(), 0.3333);
    QCOMPARE(j["class_switches"].get<int>(), 2);
    QCOMPARE(j["rows"].size(), std::size_t{4});
    QCOMPARE(j["classes"][0]["example_frame"].get<int>(), 2);
    QVERIFY(!j["classes"][1].contains("example_frame"));
    QVERIFY(j["goal"]["met"].get<bool>());
    const QString html = QString::fromStdString(evaluationHtml(e));
    QVERIFY(html.contains("<svg"));
    QVERIFY(
        html.contains("Registration 3d; the actor's neutral depth: own shape from head motion "
                      "(31 still frames, head turning 6.3° RMS"));
    QVERIFY(html.contains("the user's: K0's depth."));
    QCOMPARE(html.count("<polyline"), 2);
    QVERIFY(html.contains("LFAU_12"));
    QVERIFY(!html.contains("<script"));
    // Only the SVG namespace: the time plot and one example per class with a paired frame.
    QCOMPARE(html.count("http://"), 2);
    QCOMPARE(html.count("xmlns=\"http://www.w3.org/2000/svg\""), 2);
    QVERIFY(html.contains("frame 2, ratio 0.000"));
    QVERIFY(html.contains("no paired frame"));  // N
    const int mouthVertices = static_cast<int>(componentVertices(*findComponent("mouth")).size());
    QCOMPARE(html.count("<circle"), 2 * 3 * mouthVertices);  // two views of three masks

    const QTemporaryDir dir;
    writeEvaluation(dir.path().toStdString() + "/out", e);
    QVERIFY(QFile::exists(dir.path() + "/out/evaluation.json"));
    QVERIFY(QFile::exists(dir.path() + "/out/evaluation.html"));
  }

  void badPairs() {
    const auto ka = actorMasks();
    const std::vector<std::string> cls = {"LFAU_12", "LFAU_12", "LFAU_12", "N"};
    const PerformanceTruth actor = truth("actor.json", ka, cls);
    const DriveResult dr = constructed(ka);
    // Another script: an event at other times.
    PerformanceTruth other = truth("user.json", ka, cls);
    other.events[0].apex = 1.4;
    expectError([&] { evaluate(dr, FaceShape{}, other, actor, ClassMapping::Region); }, "user.json",
                "not the same script as actor.json: events[0] differs");
    // Another length.
    auto longer = ka;
    longer.push_back(ka.back());
    auto cls5 = cls;
    cls5.push_back("N");
    expectError(
        [&] {
          evaluate(dr, FaceShape{}, truth("user.json", longer, cls5), actor, ClassMapping::Region);
        },
        "user.json", "5 frames vs 4");
    // The track is not this truth file's performance.
    DriveResult shorter = dr;
    shorter.frames.pop_back();
    expectError(
        [&] {
          evaluate(shorter, FaceShape{}, truth("user.json", ka, cls), actor, ClassMapping::Region);
        },
        "user.json", "has 3 frames, its truth file 4");
  }

  void truthFileReadBack() {
    PerformanceScript s;
    s.fps = 10;
    PerformanceEvent ev;
    ev.className = "LFAU_12";
    ev.onset = 1.0;
    ev.apex = 1.2;
    ev.offset = 1.4;
    ev.end = 1.6;
    s.events.push_back(ev);
    PerformanceOptions o;
    o.subject = 20;
    o.seed = 3;
    const SyntheticPerformer p(s, o);
    const auto frames = performFrames(p, 1);
    const PerformanceTruth t =
        parsePerformanceTruth(serializePerformanceTruth(p, frames), "t.json");
    QCOMPARE(t.frames.size(), frames.size());
    QCOMPARE(t.subject, 20);
    QCOMPARE(t.seed, std::uint64_t{3});
    QCOMPARE(t.events.size(), std::size_t{1});
    QCOMPARE(QString::fromStdString(t.events[0].className), QString("LFAU_12"));
    for (std::size_t i = 0; i < frames.size(); ++i) {
      QCOMPARE(QString::fromStdString(t.frames[i].className),
               QString::fromStdString(frames[i].className));
      for (std::size_t v = 0; v < frames[i].mask.size(); ++v)
        QVERIFY((t.frames[i].mask[v] - frames[i].mask[v]).norm() < 1e-3);
      QCOMPARE(t.frames[i].image.size(), frames[i].truthImage.size());
      for (std::size_t v = 0; v < frames[i].truthImage.size(); ++v)
        QVERIFY((t.frames[i].image[v] - frames[i].truthImage[v]).norm() < 1e-3);
    }
    // The same script by another subject is a valid pair.
    o.subject = 21;
    const SyntheticPerformer q(s, o);
    checkSameScript(
        t, parsePerformanceTruth(serializePerformanceTruth(q, performFrames(q, 1)), "u.json"));

    // Another format, a truncated file, frames missing.
    expectError(
        [] { parsePerformanceTruth(R"({"format": "persona-track", "version": 1})", "x.json"); },
        "x.json", "not a performance truth file");
    const std::string text = serializePerformanceTruth(p, frames);
    expectError([&] { parsePerformanceTruth(text.substr(0, text.size() / 2), "cut.json"); },
                "cut.json", "corrupt");
    auto j = nlohmann::json::parse(text);
    j["frames"].erase(j["frames"].size() - 1);
    expectError([&] { parsePerformanceTruth(j.dump(), "short.json"); }, "short.json",
                "frame_count says");
    // A frame's true image points (what a tracker calibration is fitted on) cut short.
    j = nlohmann::json::parse(text);
    j["frames"][1]["landmarks_image"].erase(67);
    expectError([&] { parsePerformanceTruth(j.dump(), "points.json"); }, "points.json",
                "frames[1].landmarks_image: expected 68 points, found 67");
  }
};

QTEST_GUILESS_MAIN(TestPersonaEvaluate)
#include "test_persona_evaluate.moc"
