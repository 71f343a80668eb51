#include <QtTest>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>

#include "persona/core/error.h"
#include "persona/core/files.h"
#include "persona/core/random.h"
#include "persona/learn/augment.h"
#include "persona/learn/components.h"
#include "persona/learn/synthetic.h"
#include "persona/learn/training.h"
#include "persona/mask/mask_topology.h"
#include "persona/prep/preprocessor.h"

using namespace persona;

namespace {
Eigen::MatrixXd matrixOf(const nlohmann::json& j) {
  Eigen::MatrixXd m(j.size(), j[0].size());
  for (std::size_t i = 0; i < j.size(); ++i)
    for (std::size_t k = 0; k < j[i].size(); ++k) m(i, k) = j[i][k].get<double>();
  return m;
}
Eigen::VectorXd vectorOf(const nlohmann::json& j) {
  Eigen::VectorXd v(j.size());
  for (std::size_t i = 0; i < j.size(); ++i) v[i] = j[i].get<double>();
  return v;
}

TrainOptions quickOptions() {
  TrainOptions o;
  o.restarts = 2;
  o.maxEpochs = 200;
  o.seed = 7;
  return o;
}

std::vector<ScanResult> without(std::vector<ScanResult> v,
                                const std::function<bool(const ScanResult&)>& drop) {
  v.erase(std::remove_if(v.begin(), v.end(), drop), v.end());
  return v;
}

bool anyNoteContains(const std::vector<std::string>& notes, const QString& text) {
  for (const auto& n : notes)
    if (QString::fromStdString(n).contains(text)) return true;
  return false;
}

QString joined(const std::vector<std::string>& notes) {
  QStringList l;
  for (const auto& n : notes) l << QString::fromStdString(n);
  return l.join(" | ");
}
}  // namespace

class TestLearn : public QObject {
  Q_OBJECT
 private slots:
  // --- the component table --------------------------------------------------------------
  void componentTable() {
    QCOMPARE(components().size(), std::size_t(5));
    const Component& mouth = component(ComponentId::Mouth);
    QCOMPARE(mouth.anchor, 51);
    QCOMPARE(mouth.points.size(), std::size_t(19));  // 48..67 without the anchor
    // No context points in the table; train --mouth-nose gives the mouth the nose base.
    QVERIFY(mouth.contextPoints.empty());
    QCOMPARE(mouth.featureCount(), 2 * 19);
    QCOMPARE(noseBasePoints(), (std::vector<int>{31, 32, 33, 34, 35}));
    QCOMPARE(component(ComponentId::RightEye).anchor, 39);
    QCOMPARE(component(ComponentId::LeftBrow).anchor, 42);
    QCOMPARE(component(ComponentId::RightBrow).points.front(), 17);
    QCOMPARE(findComponent("left_eye")->points.front(), 43);
    QVERIFY(findComponent("nose") == nullptr);
    const auto mc = componentClasses(mouth);
    QCOMPARE(mc.front(), std::string("N"));
    QCOMPARE(mc.size(), std::size_t(1 + 6 + 20));
    const auto ec = componentClasses(component(ComponentId::LeftEye));
    QCOMPARE(ec.size(), std::size_t(1 + 6 + 5));
    QVERIFY(std::find(ec.begin(), ec.end(), "LFAU_12") == ec.end());
  }
  // Preprocessing lets the points it calls unused (the jaw line) lie outside the photo: no
  // component may use them, as features, as anchor, or among the stable points.
  void unusedPointsFeedNoComponent() {
    const std::vector<int> unused = PreprocessOptions::defaultUnusedPoints();
    QVERIFY(!unused.empty());
    auto isUnused = [&](int k) {
      return std::find(unused.begin(), unused.end(), k) != unused.end();
    };
    for (const auto& c : components()) {
      QVERIFY2(!isUnused(c.anchor), c.name.c_str());
      for (int p : c.points)
        QVERIFY2(!isUnused(p),
                 qPrintable(QString::fromStdString(c.name) + " uses point " + QString::number(p)));
    }
    for (int s : MaskTopology::kStablePoints) QVERIFY(!isUnused(s));
  }

  // Augmentation: deterministic per stream, copies differ from the scan by a few percent of
  // the eye distance, and without rotation, jitter or noise a copy is the scan itself.
  void augmentationPerturbsALittle() {
    const Points3& k0 = MaskTopology::standard().neutral();
    Points2 xy;
    for (int i = 0; i < ibug::kCount; ++i) xy.push_back(k0[i].head<2>());
    AugmentOptions none;
    none.rotation = none.scale = none.shift = none.noise = 0;
    Rng rng(3);
    const Points2 same = augmentPoints(k0, xy, none, rng);
    for (int i = 0; i < ibug::kCount; ++i) QVERIFY((same[i] - xy[i]).norm() < 1e-9);
    const AugmentOptions o;
    Rng a(5), b(5);
    const Points2 pa = augmentPoints(k0, xy, o, a), pb = augmentPoints(k0, xy, o, b);
    const double eyes = (xy[ibug::kLeftEyeOuter] - xy[ibug::kRightEyeOuter]).norm();
    double mean = 0;
    for (int i = 0; i < ibug::kCount; ++i) {
      QCOMPARE(pa[i], pb[i]);
      mean += (pa[i] - xy[i]).norm() / eyes / ibug::kCount;
    }
    QVERIFY2(mean > 0.001 && mean < 0.06, qPrintable(QString::number(mean)));

    // Lip closure: on an open mouth (the lower inner lip 6 mm down) each copy's three
    // inner-lip gaps shrink by one fraction drawn from [0, lipClosure], about their
    // midpoints; every other point stays where it was.
    Points3 open = k0;
    for (int i : {65, 66, 67}) open[i].y() -= 6.0;
    Points2 openXy;
    for (int i = 0; i < ibug::kCount; ++i) openXy.push_back(open[i].head<2>());
    AugmentOptions closing = none;
    closing.lipClosure = 0.8;
    Rng c(11);
    double sum = 0, smallest = 1;
    const int draws = 400;
    for (int n = 0; n < draws; ++n) {
      const Points2 p = augmentPoints(open, openXy, closing, c);
      const double f = (p[66] - p[62]).norm() / (openXy[66] - openXy[62]).norm();
      for (const auto& [u, l] : {std::pair{61, 67}, {63, 65}})
        QVERIFY(std::abs((p[l] - p[u]).norm() / (openXy[l] - openXy[u]).norm() - f) < 1e-9);
      QVERIFY((0.5 * (p[62] + p[66]) - 0.5 * (openXy[62] + openXy[66])).norm() < 1e-9);
      for (int i = 0; i < ibug::kCount; ++i)
        if (i < 61 || i == 64) QVERIFY((p[i] - openXy[i]).norm() < 1e-9);
      QVERIFY(f >= 0.2 - 1e-12 && f <= 1 + 1e-12);
      sum += f;
      smallest = std::min(smallest, f);
    }
    QVERIFY2(std::abs(sum / draws - 0.6) < 0.03, qPrintable(QString::number(sum / draws)));
    QVERIFY2(smallest < 0.25, qPrintable(QString::number(smallest)));
    closing.lipClosure = 1.5;
    bool refused = false;
    try {
      closing.check();
    } catch (const InvalidArgument& e) {
      refused = e.field() == "lipClosure";
    }
    QVERIFY(refused);
    // Closure without copies would be dropped unseen (nothing augmented, nothing recorded).
    closing.lipClosure = 0.5;
    closing.copies = 0;
    refused = false;
    try {
      closing.check();
    } catch (const InvalidArgument& e) {
      refused = e.field() == "lipClosure" && e.message().find("copies") != std::string::npos;
    }
    QVERIFY(refused);
    closing.copies = 1;
    closing.check();
  }

  void componentLabels_data() {
    QTest::addColumn<QString>("component");
    QTest::addColumn<QString>("cls");
    QTest::addColumn<QString>("label");
    QTest::newRow("mouth smile") << "mouth"
                                 << "LFAU_12"
                                 << "LFAU_12";
    QTest::newRow("eye ignores smile") << "left_eye"
                                       << "LFAU_12"
                                       << "N";
    QTest::newRow("mouth ignores brow") << "mouth"
                                        << "UFAU_2"
                                        << "N";
    QTest::newRow("brow raise") << "right_brow"
                                << "UFAU_2"
                                << "UFAU_2";
    QTest::newRow("emotion on eye") << "right_eye"
                                    << "E_FEAR"
                                    << "E_FEAR";
    QTest::newRow("emotion on mouth") << "mouth"
                                      << "E_HAPPY"
                                      << "E_HAPPY";
    QTest::newRow("neutral") << "left_brow"
                             << "N"
                             << "N";
    QTest::newRow("combined AU unused") << "mouth"
                                        << "CAU_A12A25"
                                        << "";
  }
  void componentLabels() {
    QFETCH(QString, component);
    QFETCH(QString, cls);
    QFETCH(QString, label);
    QCOMPARE(QString::fromStdString(
                 componentLabel(*findComponent(component.toStdString()), cls.toStdString())),
             label);
  }
  void actionMapping_data() {
    QTest::addColumn<QString>("component");
    QTest::addColumn<QString>("cls");
    QTest::addColumn<QString>("label");
    QTest::newRow("brow raise is not an eye class") << "right_eye"
                                                    << "UFAU_1"
                                                    << "N";
    QTest::newRow("brow raise is a brow class") << "right_brow"
                                                << "UFAU_1"
                                                << "UFAU_1";
    QTest::newRow("eyes closed is not a brow class") << "left_brow"
                                                     << "UFAU_43"
                                                     << "N";
    QTest::newRow("eyes closed is an eye class") << "left_eye"
                                                 << "UFAU_43"
                                                 << "UFAU_43";
    QTest::newRow("happiness (AU 6) on the eye") << "left_eye"
                                                 << "E_HAPPY"
                                                 << "E_HAPPY";
    QTest::newRow("happiness not on the brow") << "left_brow"
                                               << "E_HAPPY"
                                               << "N";
    QTest::newRow("sadness (AU 1+4) on the brow") << "right_brow"
                                                  << "E_SADNESS"
                                                  << "E_SADNESS";
    QTest::newRow("sadness not on the eye") << "right_eye"
                                            << "E_SADNESS"
                                            << "N";
    QTest::newRow("mouth keeps its region") << "mouth"
                                            << "LFAU_9"
                                            << "LFAU_9";
    QTest::newRow("mouth ignores upper AUs") << "mouth"
                                             << "UFAU_4"
                                             << "N";
  }
  void actionMapping() {
    QFETCH(QString, component);
    QFETCH(QString, cls);
    QFETCH(QString, label);
    const Component& c = *findComponent(component.toStdString());
    QCOMPARE(QString::fromStdString(componentLabel(c, cls.toStdString(), ClassMapping::Action)),
             label);
    const auto classes = componentClasses(c, ClassMapping::Action);
    QCOMPARE(std::find(classes.begin(), classes.end(), cls.toStdString()) != classes.end(),
             label == cls);
  }
  void actionUnits() {
    const ExpressionClass fear{"E_FEAR", Category::Emotion, "FEAR", FaceRegion::Both,
                               "fear (AU 1+2+4+5+20+26)"};
    QCOMPARE(actionUnitsOf(fear), (std::vector<int>{1, 2, 4, 5, 20, 26}));
    QCOMPARE(actionUnitsOf(*findClass("E_HAPPY")), (std::vector<int>{6, 12, 25}));
    QCOMPARE(actionUnitsOf(*findClass("LFAU_12LW")), (std::vector<int>{12}));
    QCOMPARE(actionUnitsOf(*findClass("UFAU_43")), (std::vector<int>{43}));
    QVERIFY(actionUnitsOf(*findClass("N")).empty());
    QCOMPARE(componentClasses(component(ComponentId::Mouth), ClassMapping::Action),
             componentClasses(component(ComponentId::Mouth)));
    QVERIFY(classMappingFromString("action") == ClassMapping::Action);
    QVERIFY_THROWS_EXCEPTION(InvalidArgument, classMappingFromString("finest"));
  }
  void acceptedConfusions() {
    QVERIFY(acceptedConfusion("LFAU_26", "LFAU_27"));
    QVERIFY(acceptedConfusion("LFAU_34", "LFAU_23"));
    QVERIFY(acceptedConfusion("N", "N"));
    QVERIFY(!acceptedConfusion("LFAU_26", "LFAU_25"));
    QVERIFY(!acceptedConfusion("LFAU_23", "LFAU_27"));
  }

  // --- features ---------------------------------------------------------------------------
  void anchoredDisplacement() {
    Points2 neutral = ibug::meanFace();
    Points2 expr = neutral;
    // Translating the whole face changes nothing; moving point 54 by (1, 2) does.
    for (auto& p : expr) p += Point2(5, -3);
    const Component& mouth = component(ComponentId::Mouth);
    QVERIFY(componentFeatures(mouth, expr, neutral).norm() < 1e-12);
    expr[54] += Point2(1, 2);
    const Eigen::VectorXd f = componentFeatures(mouth, expr, neutral);
    const auto at = std::find(mouth.points.begin(), mouth.points.end(), 54) - mouth.points.begin();
    QCOMPARE(f[2 * at], 1.0);
    QCOMPARE(f[2 * at + 1], 2.0);
    QCOMPARE(f.norm(), std::sqrt(5.0));
    // Moving the anchor moves every other point relative to it.
    expr = neutral;
    expr[51] += Point2(0, 1);
    QCOMPARE(componentFeatures(mouth, expr, neutral)[1], -1.0);
    // Context points come after the lips, anchored on the lip like them: a nose wrinkle's
    // raised nostril wing 35 is its own feature, and moves no lip feature; without the
    // context the lips do not see it.
    expr = neutral;
    expr[35] += Point2(0, -2);
    QVERIFY(componentFeatures(mouth, expr, neutral).norm() < 1e-12);
    Component withNose = mouth;
    withNose.contextPoints = noseBasePoints();
    const Eigen::VectorXd nose = componentFeatures(withNose, expr, neutral);
    QCOMPARE(nose.size(), Eigen::Index(2 * (19 + 5)));
    QCOMPARE(nose[2 * (19 + 4) + 1], -2.0);
    QCOMPARE(nose.norm(), 2.0);
    QVERIFY_THROWS_EXCEPTION(InvalidArgument, componentFeatures(mouth, Points2(10), neutral));
  }

  // Standardisation and PCA against numpy/scikit-learn (tests/data/learn/make_pca_reference.py).
  void pcaMatchesScikitLearn() {
    const auto ref = nlohmann::json::parse(
        readTextFile(std::string(PERSONA_TEST_DATA) + "/learn/pca_reference.json"));
    const Eigen::MatrixXd x = matrixOf(ref["x"]);
    const Standardizer s = Standardizer::fit(x);
    QVERIFY((s.mean - vectorOf(ref["mean"])).cwiseAbs().maxCoeff() < 1e-6);
    QVERIFY((s.sd - vectorOf(ref["scale"])).cwiseAbs().maxCoeff() < 1e-6);
    const Eigen::MatrixXd z = s.apply(x);
    QVERIFY((z - matrixOf(ref["z"])).cwiseAbs().maxCoeff() < 1e-6);
    const Pca p = Pca::fit(z, 1.0);
    const Eigen::VectorXd ev = vectorOf(ref["explained_variance"]);
    const Eigen::VectorXd evr = vectorOf(ref["explained_variance_ratio"]);
    const Eigen::MatrixXd comps = matrixOf(ref["components"]);
    const Eigen::MatrixXd proj = matrixOf(ref["projection"]);
    QVERIFY((p.mean - vectorOf(ref["pca_mean"])).cwiseAbs().maxCoeff() < 1e-6);
    // Axes with variance (the constant column leaves one axis of zero variance, whose
    // direction is arbitrary).
    int axes = 0;
    while (axes < evr.size() && evr[axes] > 1e-9) ++axes;
    QCOMPARE(axes, 11);
    QVERIFY(p.explainedVariance.size() >= axes);
    for (int i = 0; i < axes; ++i) {
      QVERIFY2(std::abs(p.explainedVariance[i] - ev[i]) < 1e-6, qPrintable(QString::number(i)));
      QVERIFY(std::abs(p.explainedRatio[i] - evr[i]) < 1e-6);
      QVERIFY2((p.basis.row(i) - comps.row(i)).cwiseAbs().maxCoeff() < 1e-6,
               qPrintable(QString::number(i)));
    }
    const Pca p5 = Pca::fitDimensions(z, 5);
    QVERIFY((p5.project(z) - proj.leftCols(5)).cwiseAbs().maxCoeff() < 1e-6);
    // The dimension chosen by explained variance: smallest k reaching the target.
    const auto cum = p.cumulativeRatio();
    const Pca p95 = Pca::fit(z, 0.95);
    QVERIFY(cum[p95.dimensions() - 1] >= 0.95);
    QVERIFY(cum[p95.dimensions() - 2] < 0.95);
    QCOMPARE(Pca::fit(z, 0.95, 2).dimensions(), 2);
    QVERIFY_THROWS_EXCEPTION(InvalidArgument, Pca::fit(z.topRows(1), 0.9));
    QVERIFY_THROWS_EXCEPTION(InvalidArgument, Pca::fit(z, 1.5));
  }

  // --- interpretation ---------------------------------------------------------------------
  void interpretation_data() {
    QTest::addColumn<QVector<double>>("scores");
    QTest::addColumn<QString>("kind");
    QTest::addColumn<QString>("label");
    QTest::newRow("simple") << QVector<double>{0.9, 0.2, -0.5} << "simple"
                            << "A";
    QTest::newRow("composite") << QVector<double>{0.5, 0.8, 0.49} << "composite"
                               << "B/A";
    QTest::newRow("runner-up exactly l2 x best is simple")
        << QVector<double>{1.0, 0.6, 0.0} << "simple"
        << "A";
    QTest::newRow("unknown below l1") << QVector<double>{0.05, 0.09, -1.0} << "unknown"
                                      << "";
    QTest::newRow("best exactly l1 is known") << QVector<double>{0.1, -1.0, -1.0} << "simple"
                                              << "A";
    QTest::newRow("all negative") << QVector<double>{-0.2, -0.1, -0.9} << "unknown"
                                  << "";
    QTest::newRow("tie goes to the lower index") << QVector<double>{0.3, 0.7, 0.7} << "composite"
                                                 << "B/C";
  }
  void interpretation() {
    QFETCH(QVector<double>, scores);
    QFETCH(QString, kind);
    QFETCH(QString, label);
    const std::vector<std::string> classes{"A", "B", "C"};
    const Interpretation in = interpret(std::vector<double>(scores.begin(), scores.end()), classes);
    QCOMPARE(QString::fromStdString(std::string(toString(in.kind))), kind);
    QCOMPARE(QString::fromStdString(in.label), label);
  }
  void interpretationOptions() {
    const std::vector<std::string> classes{"A", "B"};
    InterpretationThresholds t;
    t.l1 = 0.5;
    QVERIFY(interpret({0.4, 0.0}, classes, t).kind == Interpretation::Kind::Unknown);
    t = {};
    t.l2 = 0.9;
    QVERIFY(interpret({1.0, 0.8}, classes, t).kind == Interpretation::Kind::Simple);
    QVERIFY_THROWS_EXCEPTION(InvalidArgument, interpret({1.0}, classes, t));
  }

  // A face's components read together: an emotion two other components read pulls a third
  // that can read it and nearly does; one vote, a clear reading, or the rule off do not.
  void emotionAgreement() {
    const std::vector<std::string> mouth{"N", "E_ANGER", "LFAU_23"}, eye{"N", "E_ANGER", "E_HAPPY"},
        brow{"N", "E_ANGER", "UFAU_4"};
    auto face = [&](std::vector<double> m, std::vector<double> r, std::vector<double> l,
                    double agreement) {
      std::vector<std::vector<double>> s{std::move(m), std::move(r), std::move(l)};
      InterpretationThresholds t;
      t.emotionAgreement = agreement;
      std::vector<std::string> labels;
      for (const auto& in : interpretFace({&s[0], &s[1], &s[2]}, {&mouth, &eye, &brow}, t))
        labels.push_back(in.label);
      return labels;
    };
    using L = std::vector<std::string>;
    // Mouth and eye read anger; the brow reads AU 4 with anger close behind.
    const std::vector<double> angryMouth{-0.9, 0.8, -0.5}, angryEye{-0.8, 0.7, -0.9},
        browAu4{-0.9, 0.1, 0.8};
    QCOMPARE(face(angryMouth, angryEye, browAu4, 1.0), (L{"E_ANGER", "E_ANGER", "E_ANGER/UFAU_4"}));
    QCOMPARE(face(angryMouth, angryEye, browAu4, 0.0), (L{"E_ANGER", "E_ANGER", "UFAU_4"}));
    // A smaller gain is not enough against a clear reading: 0.1 + 0.5 < 0.8.
    QCOMPARE(face(angryMouth, angryEye, browAu4, 0.5), (L{"E_ANGER", "E_ANGER", "UFAU_4/E_ANGER"}));
    QCOMPARE(face(angryMouth, angryEye, {-0.9, -0.9, 0.8}, 0.5),
             (L{"E_ANGER", "E_ANGER", "UFAU_4"}));
    // One other component is not a vote: the eye alone does not move the brow.
    QCOMPARE(face({0.9, -0.9, -0.5}, angryEye, browAu4, 1.0), (L{"N", "E_ANGER", "UFAU_4"}));
    // An unknown component does not vote, and can be read again: the brow was unknown.
    QCOMPARE(face(angryMouth, angryEye, {-0.9, -0.2, -0.5}, 1.0),
             (L{"E_ANGER", "E_ANGER", "E_ANGER"}));
    QCOMPARE(face(angryMouth, angryEye, {-0.9, -0.2, -0.5}, 0.0), (L{"E_ANGER", "E_ANGER", ""}));
    // The readings the rule changed say so; the others do not.
    {
      std::vector<std::vector<double>> f{angryMouth, angryEye, browAu4};
      const auto in = interpretFace({&f[0], &f[1], &f[2]}, {&mouth, &eye, &brow}, {});
      QVERIFY(!in[0].agreed && !in[1].agreed && in[2].agreed);
      f[2] = {-0.9, -0.9, 0.8};  // raised, but still read UFAU_4 alone
      InterpretationThresholds half;
      half.emotionAgreement = 0.5;
      QVERIFY(!interpretFace({&f[0], &f[1], &f[2]}, {&mouth, &eye, &brow}, half)[2].agreed);
    }
    // A component without the emotion among its classes keeps its reading.
    const std::vector<std::string> noAnger{"N", "UFAU_4", "UFAU_1"};
    std::vector<std::vector<double>> s{angryMouth, angryEye, {-0.9, 0.8, 0.1}};
    const auto in = interpretFace({&s[0], &s[1], &s[2]}, {&mouth, &eye, &noAnger}, {});
    QCOMPARE(QString::fromStdString(in[2].label), QString("UFAU_4"));
    QVERIFY_THROWS_EXCEPTION(InvalidArgument, interpretFace({&s[0]}, {&mouth, &eye}, {}));
  }

  // --- training: determinism, accuracy, bad input ----------------------------------------
  void sameSeedSameModelBytes() {
    SyntheticLandmarkOptions so;
    so.subjects = 12;
    const auto data = syntheticLandmarkResults(so);
    TrainOptions o = quickOptions();
    o.threads = 2;
    const std::string a = serializeModel(train(data, o).model);
    o.threads = 1;  // thread count must not matter
    const std::string b = serializeModel(train(data, o).model);
    QVERIFY(a == b);
    o.seed = 8;
    const std::string c = serializeModel(train(data, o).model);
    QVERIFY(a != c);
    o.kind = ClassifierKind::Svm;
    QVERIFY(serializeModel(train(data, o).model) == serializeModel(train(data, o).model));
  }

  void heldOutSubjectAccuracy() {
    // Harder than the defaults: small displacements, strong noise, so that the classes
    // overlap and a broken split or feature would show.
    SyntheticLandmarkOptions so;
    so.subjects = 40;
    so.magnitude = 1.5;
    so.noise = 0.35;
    so.seed = 3;
    TrainOptions o = quickOptions();
    o.restarts = 3;
    o.maxEpochs = 400;
    const TrainResult r = train(syntheticLandmarkResults(so), o);
    QCOMPARE(r.report.components.size(), std::size_t(5));
    QCOMPARE(r.report.testSubjects.size(), std::size_t(8));
    // No subject in two of the sets.
    for (const auto& t : r.report.testSubjects) {
      QVERIFY(std::find(r.report.trainSubjects.begin(), r.report.trainSubjects.end(), t) ==
              r.report.trainSubjects.end());
      QVERIFY(std::find(r.report.validationSubjects.begin(), r.report.validationSubjects.end(),
                        t) == r.report.validationSubjects.end());
    }
    for (const auto& e : r.report.components) {
      const double level = acceptanceLevel(e.component);
      qInfo("%s: held-out accuracy %.3f", e.component.c_str(), e.accuracy);
      QVERIFY2(e.accuracy >= level,
               qPrintable(QString::fromStdString(e.component) + " " + QString::number(e.accuracy)));
      QVERIFY(e.acceptedAccuracy >= e.accuracy);
      int total = 0, diag = 0;
      for (std::size_t i = 0; i < e.confusion.size(); ++i)
        for (std::size_t j = 0; j < e.confusion.size(); ++j) {
          total += e.confusion[i][j];
          diag += i == j ? e.confusion[i][j] : 0;
        }
      QCOMPARE(total, e.testSamples);
      QCOMPARE(static_cast<double>(diag) / total, e.accuracy);
      QVERIFY(e.pcaDimensions >= 1 && e.cumulativeVariance[e.pcaDimensions - 1] >= 0.95);
    }
    // The 8 held-out subjects × (2 neutrals + 31 classes) mouth samples.
    QCOMPARE(r.report.components[0].testSamples, 8 * 33);
    // The model classifies a held-out scan the way the evaluation did.
    const FrameClassifier fc(r.model);
    const Dataset d = buildDataset(syntheticLandmarkResults(so));
    int agree = 0, n = 0;
    for (const auto& s : d.scans) {
      if (std::find(r.report.testSubjects.begin(), r.report.testSubjects.end(),
                    s.id.subjectName()) == r.report.testSubjects.end())
        continue;
      const auto res = fc.classifyRegistered(s.points, d.neutrals.at(s.id.subject));
      QCOMPARE(res.size(), std::size_t(5));
      agree += res[0].classes[res[0].interpretation.first] ==
               componentLabel(component(ComponentId::Mouth), s.className);
      ++n;
    }
    QCOMPARE(static_cast<double>(agree) / n, r.report.components[0].accuracy);
  }

  void svmClassifier() {
    SyntheticLandmarkOptions so;
    so.subjects = 20;
    so.magnitude = 1.5;
    TrainOptions o = quickOptions();
    o.kind = ClassifierKind::Svm;
    const TrainResult r = train(syntheticLandmarkResults(so), o);
    QCOMPARE(r.model.provenance.classifier, std::string("svm"));
    for (const auto& e : r.report.components) {
      qInfo("svm %s: held-out accuracy %.3f", e.component.c_str(), e.accuracy);
      QVERIFY2(e.accuracy >= acceptanceLevel(e.component),
               qPrintable(QString::fromStdString(e.component)));
    }
    // Scores of an svm are about [-1, 1] too.
    const FrameClassifier fc(parseModel(serializeModel(r.model), "svm model"));
    const Dataset d = buildDataset(syntheticLandmarkResults(so));
    const auto res = fc.classifyRegistered(d.scans[5].points, d.neutrals.at(d.scans[5].id.subject));
    for (double s : res[0].scores) QVERIFY(s >= -1.0 && s <= 1.0);
  }

  // A rare class that cannot be told from the common one (as a brow AU for the eye among
  // neutral eyes) must not take over the others' scores: three 2D classes, 0 (80 %) and
  // 2 (5 %) drawn alike, 1 (15 %) apart.
  void indistinguishableClass_data() {
    QTest::addColumn<int>("kind");
    QTest::newRow("mlp") << int(ClassifierKind::Mlp);
    QTest::newRow("svm") << int(ClassifierKind::Svm);
  }
  void indistinguishableClass() {
    QFETCH(int, kind);
    Rng rng(5);
    const int n = 300;
    Eigen::MatrixXd x(n, 2);
    std::vector<int> y(n);
    std::vector<bool> val(n);
    for (int i = 0; i < n; ++i) {
      y[i] = i % 20 == 0 ? 2 : (i % 20 < 4 ? 1 : 0);
      const double cx = y[i] == 1 ? 3.0 : 0.0;
      x(i, 0) = cx + normal(rng, 0, 0.5);
      x(i, 1) = normal(rng, 0, 0.5);
      val[i] = i % 7 == 3;
    }
    ClassifierOptions o;
    o.kind = static_cast<ClassifierKind>(kind);
    o.restarts = 2;
    TrainedClassifier t;
    try {
      t = trainClassifier(x, y, val, 3, o);
    } catch (const std::exception& e) {
      QFAIL(e.what());
    }
    const ClassifierRuntime rt(t);
    const auto p = rt.predict(x);
    int ones = 0, onesRight = 0, others = 0, othersAsOne = 0;
    for (int i = 0; i < n; ++i) {
      if (y[i] == 1) {
        ++ones;
        onesRight += p[i] == 1;
      } else {
        ++others;
        othersAsOne += p[i] == 1;
      }
    }
    QVERIFY2(onesRight >= 0.95 * ones, qPrintable(QString::number(onesRight)));
    QVERIFY2(othersAsOne <= 0.05 * others, qPrintable(QString::number(othersAsOne)));
    QVERIFY(t.validationAccuracy > 0.55);
  }

  void imageFrameRegistration() {
    // Image pixels = similarity of (x, -y); classifying pixels must equal classifying the
    // mask-frame points.
    SyntheticLandmarkOptions so;
    so.subjects = 10;
    const auto data = syntheticLandmarkResults(so);
    const TrainResult r = train(data, quickOptions());
    const FrameClassifier fc(r.model);
    const Dataset d = buildDataset(data);
    const auto& s = d.scans[40];
    const double a = 0.1, scale = 3.2;
    auto toPixels = [&](const Points2& pts) {
      Points2 out;
      for (const auto& p : pts) {
        const Point2 q(std::cos(a) * p.x() - std::sin(a) * p.y(),
                       std::sin(a) * p.x() + std::cos(a) * p.y());
        out.emplace_back(240 + scale * q.x(), 300 - scale * q.y());
      }
      return out;
    };
    // Use the reference as the neutral so that registration is exactly invertible.
    Points2 expr = s.points, neutral = d.neutrals.at(s.id.subject);
    Points2 stableNeutral, stableReference;
    for (int k : MaskTopology::kStablePoints) {
      stableNeutral.push_back(neutral[k]);
      stableReference.push_back(r.model.reference[k]);
    }
    const Similarity2 toRef = procrustes(stableNeutral, stableReference).to_from_from;
    for (auto& p : expr) p = toRef.apply(p);
    for (auto& p : neutral) p = toRef.apply(p);
    const auto viaPixels = fc.classifyImage(toPixels(expr), toPixels(neutral));
    const Similarity2 exprToRef = registerToReference(toPixels(expr), r.model.reference);
    Points2 exprBack;
    for (const auto& p : toPixels(expr)) exprBack.push_back(exprToRef.apply(flipImageY(p)));
    const Points2 viaFrame = toReferenceFrame(toPixels(expr), r.model.reference);
    for (std::size_t i = 0; i < exprBack.size(); ++i) QCOMPARE(viaFrame[i], exprBack[i]);
    const auto direct = fc.classifyRegistered(exprBack, neutral);
    for (std::size_t k = 0; k < direct.size(); ++k)
      for (std::size_t c = 0; c < direct[k].scores.size(); ++c)
        QVERIFY(std::abs(direct[k].scores[c] - viaPixels[k].scores[c]) < 1e-4);
    QVERIFY_THROWS_EXCEPTION(DataError, fc.classifyImage(Points2(5), neutral));  // bad data, exit 3
  }

  void subjectWithoutNeutral() {
    SyntheticLandmarkOptions so;
    so.subjects = 10;
    const auto data = without(syntheticLandmarkResults(so), [](const ScanResult& r) {
      return r.id.subject == 3 && r.className == "N";
    });
    const TrainResult r = train(data, quickOptions());
    QVERIFY2(
        anyNoteContains(r.report.notes, "bs003: no accepted neutral scan; its 31 scans dropped"),
        qPrintable(joined(r.report.notes)));
    QCOMPARE(r.model.provenance.subjectCount, 9);
    QCOMPARE(r.report.components.size(), std::size_t(5));
  }

  void classWithOneSample() {
    SyntheticLandmarkOptions so;
    so.subjects = 10;
    auto data = without(syntheticLandmarkResults(so), [](const ScanResult& r) {
      return r.className == "LFAU_28" && r.id.subject != 4;
    });
    TrainOptions o = quickOptions();
    o.testFraction = 0.0;
    const TrainResult r = train(data, o);
    QVERIFY2(anyNoteContains(r.report.notes,
                             "mouth: class LFAU_28 has 1 training sample (2 needed); dropped"),
             qPrintable(joined(r.report.notes)));
    const ComponentModel* mouth = r.model.find("mouth");
    QVERIFY(mouth);
    QVERIFY(std::find(mouth->classes.begin(), mouth->classes.end(), "LFAU_28") ==
            mouth->classes.end());
    QCOMPARE(mouth->classes.size(), std::size_t(26));
  }

  void emptyComponent() {
    SyntheticLandmarkOptions so;
    so.subjects = 8;
    // Only neutral and lower-face scans: eyes and brows have nothing but N.
    auto data = without(syntheticLandmarkResults(so), [](const ScanResult& r) {
      return r.id.category == Category::UpperAU || r.id.category == Category::Emotion;
    });
    data.push_back(data.front());
    data.back().status = ScanStatus::Rejected;
    data.push_back(data.front());
    data.back().className = "CAU_A12A25";
    data.back().id.category = Category::CombinedAU;
    const TrainResult r = train(data, quickOptions());
    QCOMPARE(r.model.components.size(), std::size_t(1));
    QCOMPARE(r.model.components[0].component, std::string("mouth"));
    QVERIFY2(anyNoteContains(r.report.notes,
                             "left_eye: only class N has enough samples; component not trained"),
             qPrintable(joined(r.report.notes)));
    QVERIFY(anyNoteContains(r.report.notes, "1 rejected scans not used"));
    QVERIFY(anyNoteContains(r.report.notes, "outside the class table not used (CAU_A12A25)"));
    // Nothing at all to train: a clear error.
    auto neutralsOnly = without(data, [](const ScanResult& s) { return s.className != "N"; });
    QVERIFY_THROWS_EXCEPTION(DataError, train(neutralsOnly, quickOptions()));
    QVERIFY_THROWS_EXCEPTION(DataError, train(std::vector<ScanResult>{}, quickOptions()));
  }

  // train --mouth-nose: the mouth's features take the nose base, the model records it, and
  // classification computes the same features from the model (a nostril raise moves the
  // mouth's coordinates; without the option it does not).
  void mouthNoseContext() {
    SyntheticLandmarkOptions so;
    so.subjects = 8;
    const auto data = syntheticLandmarkResults(so);
    TrainOptions o = quickOptions();
    o.mouthNose = true;
    const Model withNose = train(data, o).model;
    const Model lipsOnly = train(data, quickOptions()).model;
    QCOMPARE(withNose.components[0].component, std::string("mouth"));
    QCOMPARE(withNose.components[0].contextPoints, noseBasePoints());
    QCOMPARE(withNose.components[0].standardizer.mean.size(), Eigen::Index(2 * (19 + 5)));
    QVERIFY(withNose.components[1].contextPoints.empty());
    QVERIFY(lipsOnly.components[0].contextPoints.empty());
    const std::string text = serializeModel(withNose);
    QCOMPARE(parseModel(text, "m.json").components[0].contextPoints, noseBasePoints());
    QCOMPARE(serializeModel(parseModel(text, "m.json")), text);
    Points2 neutral = withNose.reference;
    Points2 wrinkle = neutral;
    wrinkle[31] += Point2(0, 2);
    wrinkle[35] += Point2(0, 2);
    const FrameClassifier nose(withNose), lips(lipsOnly);
    QVERIFY((nose.componentCoordinates(0, wrinkle, neutral) -
             nose.componentCoordinates(0, neutral, neutral))
                .norm() > 0.1);
    QVERIFY((lips.componentCoordinates(0, wrinkle, neutral) -
             lips.componentCoordinates(0, neutral, neutral))
                .norm() < 1e-12);
  }

  // --- the model file ---------------------------------------------------------------------
  void modelFile() {
    SyntheticLandmarkOptions so;
    so.subjects = 8;
    const TrainResult r = train(syntheticLandmarkResults(so), quickOptions());
    const std::string text = serializeModel(r.model);
    QCOMPARE(serializeModel(parseModel(text, "m.json")), text);
    const auto dir = std::filesystem::temp_directory_path() /
                     ("persona_test_learn_" + std::to_string(::getpid()));
    std::filesystem::create_directories(dir);
    const auto path = dir / "model.json";
    writeModel(path, r.model);
    QCOMPARE(serializeModel(readModel(path)), text);
    const Model loaded = readModel(path);
    QCOMPARE(loaded.provenance.seed, std::uint64_t(7));
    QCOMPARE(loaded.provenance.scanCount, 8 * 33);
    QCOMPARE(loaded.components.size(), std::size_t(5));

    auto expectError = [&](const std::string& content, const QString& part, bool version) {
      writeFileAtomic(path, content);
      try {
        readModel(path);
        QFAIL(qPrintable("no error: " + part));
      } catch (const VersionError& e) {
        QVERIFY(version);
        QVERIFY2(QString(e.what()).contains(QString::fromStdString(path.string())), e.what());
        QVERIFY2(QString(e.what()).contains(part), e.what());
      } catch (const FormatError& e) {
        QVERIFY2(!version, e.what());
        QVERIFY2(QString(e.what()).contains(QString::fromStdString(path.string())), e.what());
        QVERIFY2(QString(e.what()).contains(part), e.what());
      }
    };
    auto j = nlohmann::json::parse(text);
    j["version"] = 2;
    expectError(j.dump(), "newer version", true);
    expectError(text.substr(0, text.size() / 2), "corrupt JSON", false);
    expectError("{\"format\": \"something-else\"}", "not a model file", false);
    j = nlohmann::json::parse(text);
    j["components"][1]["pca"].erase("basis");
    expectError(j.dump(), "components[1].pca.basis", false);
    j = nlohmann::json::parse(text);
    j["components"][0]["standardizer"]["sd"][3] = "x";
    expectError(j.dump(), "components[0].standardizer.sd[3]", false);
    j = nlohmann::json::parse(text);
    j["components"][2]["classifier"]["opencv"][0] = "{ \"format\": 3, \"layer_sizes\": [";
    expectError(j.dump(), "left_eye: stored classifier cannot be read", false);
    // A whole number below its field's lower bound (nlohmann reads it as unsigned).
    j = nlohmann::json::parse(text);
    j["provenance"]["restarts"] = 0;
    expectError(j.dump(), "provenance.restarts: expected a whole number >= 1, found 0", false);
    // A model whose component points are not this version's table: its numbers would be
    // read against other landmarks, so it is refused with what to do.
    j = nlohmann::json::parse(text);
    auto points = j["components"][0]["points"].get<std::vector<int>>();
    points.pop_back();
    j["components"][0]["points"] = points;
    expectError(j.dump(), "components[0].points", false);
    expectError(j.dump(), "train the model again", false);
    j = nlohmann::json::parse(text);
    j["components"][3]["anchor"] = 42;
    expectError(j.dump(), "components[3].anchor", false);
    expectError(j.dump(), "right_brow features are on other landmarks (anchor 42", false);
    // Context points must lie outside the component, once each.
    for (const auto& [bad, what] : std::vector<std::pair<int, const char*>>{
             {68, "0..67"}, {51, "landmark 51"}, {60, "landmark 60"}, {33, "landmark 33"}}) {
      j = nlohmann::json::parse(text);
      j["components"][0]["context_points"] = {33, bad};
      expectError(j.dump(), "components[0].context_points[1]", false);
      expectError(j.dump(), what, false);
    }
    // A model written before context points existed has none, and reads as before.
    j = nlohmann::json::parse(text);
    j["components"][0].erase("context_points");
    writeFileAtomic(path, j.dump());
    QCOMPARE(serializeModel(readModel(path)), text);
    // The emotion agreement is the model's; a model written before it (no key) reads each
    // component alone, and keeps its identity.
    QCOMPARE(nlohmann::json::parse(text)["thresholds"].value("emotion_agreement", -1.0),
             InterpretationThresholds{}.emotionAgreement);
    j = nlohmann::json::parse(text);
    j["thresholds"].erase("emotion_agreement");
    const Model before = parseModel(j.dump(), "m.json");
    QCOMPARE(before.thresholds.emotionAgreement, 0.0);
    QVERIFY(nlohmann::json::parse(serializeModel(before)) == j);
    j["thresholds"]["emotion_agreement"] = 2.5;
    expectError(j.dump(), "thresholds.emotion_agreement: must be in [0, 2]", false);
    // The training's augmentation is recorded; a model trained without any has no "augment",
    // as models written before it was recorded.
    QVERIFY(!nlohmann::json::parse(text)["provenance"].contains("augment"));
    Model augmented = r.model;
    augmented.provenance.augment.copies = 3;
    augmented.provenance.augment.noise = 0.01;
    augmented.provenance.augment.lipClosure = 0.5;
    const std::string augmentedText = serializeModel(augmented);
    const Model back = parseModel(augmentedText, "m.json");
    QCOMPARE(back.provenance.augment.copies, 3);
    QCOMPARE(back.provenance.augment.noise, 0.01);
    QCOMPARE(back.provenance.augment.lipClosure, 0.5);
    QCOMPARE(back.provenance.augment.rotation, AugmentOptions{}.rotation);
    QCOMPARE(serializeModel(back), augmentedText);
    // The training report records it the same way (and not at all without augmentation).
    QVERIFY(!nlohmann::json::parse(reportJson(r.report, r.model)).contains("augment"));
    const auto reported = nlohmann::json::parse(reportJson(r.report, augmented))["augment"];
    QVERIFY(reported == nlohmann::json::parse(augmentedText)["provenance"]["augment"]);
    QCOMPARE(reported.value("lip_closure", 0.0), 0.5);
    j = nlohmann::json::parse(augmentedText);
    j["provenance"]["augment"]["noise"] = 0.5;
    expectError(j.dump(), "provenance.augment.noise", false);
    expectError(j.dump(), "must be 0..0.2", false);
    j = nlohmann::json::parse(augmentedText);
    j["provenance"]["augment"]["copies"] = 0;
    expectError(j.dump(), "provenance.augment.copies", false);
    j = nlohmann::json::parse(augmentedText);
    j["provenance"]["augment"].erase("shift");
    expectError(j.dump(), "provenance.augment.shift", false);
    j = nlohmann::json::parse(augmentedText);  // the file's name for it, not the member's
    j["provenance"]["augment"]["lip_closure"] = 1.5;
    expectError(j.dump(), "provenance.augment.lip_closure: must be 0..1", false);
    std::filesystem::remove_all(dir);
  }
};

QTEST_APPLESS_MAIN(TestLearn)
#include "test_learn.moc"
