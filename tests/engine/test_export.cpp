// The export layer: keyframes read back from their file, glTF scenes of the standard mask
// with morph targets per Persona mask and per frame (checked against the dense output), the
// glTF writer's accessors (read from the written JSON, not through tinygltf), FAPUs and FAPs.
#include <QtTest>
#include <cstring>
#include <nlohmann/json.hpp>

#include "persona/core/error.h"
#include "persona/export/fap.h"
#include "persona/export/gltf.h"
#include "persona/export/keyframe_export.h"
#include "persona/mask/mask_topology.h"
#include "support/test_support.h"

using namespace persona;
using persona::test::expectError;

namespace {
const std::vector<std::string> kComponents = {"mouth", "right_eye", "left_eye", "right_brow",
                                              "left_brow"};

// K0 as the dense output makes a face of it (derived vertices re-derived from its iBUG
// points), so that a neutral of the fixture is exactly the face made of neutrals.
Points3 neutralFace() {
  const Points3& k0 = MaskTopology::standard().neutral();
  return composeFace(kComponents, std::vector<const Points3*>(kComponents.size(), &k0), k0);
}

// The neutral face with some vertices moved (mm).
Points3 moved(const std::vector<std::pair<int, Point3>>& shifts) {
  Points3 m = neutralFace();
  for (const auto& [v, d] : shifts) m[static_cast<std::size_t>(v)] += d;
  return m;
}

// A Persona on K0 with two mouth classes and one left-brow class, and a drive result of 12
// frames at 25 frames/s: keyframes of the mouth at 2 (LFAU_26 mask 0), 6 (LFAU_12 mask 1) and
// 9 (LFAU_26 mask 1), of the left brow at 4; frame 7 untracked; the right eye classified
// but unmatched.
struct Fixture {
  Persona persona;
  DriveResult keys;
  Fixture() {
    const Points3 k0 = neutralFace();
    persona.modelIdentity = "fnv1a64:00000000000000aa";
    persona.neutral.rule = "frame";
    persona.neutral.frames = {0};
    persona.neutral.points.assign(68, Point2::Zero());
    persona.neutral.mask = k0;
    auto mask = [](Points3 v, int frame) {
      PersonaMask m;
      m.vertices = std::move(v);
      m.source.frame = frame;
      m.source.time = frame / 30.0;
      return m;
    };
    PersonaComponent mouth;
    mouth.component = "mouth";
    PersonaClass lf12, lf26;
    lf12.label = "LFAU_12";
    lf12.masks = {mask(moved({{48, {-2, 1, 0}}, {54, {2, 1, 0}}}), 10),
                  mask(moved({{48, {-3, 2, 0.5}}, {54, {3, 2, 0.5}}}), 11)};
    lf26.label = "LFAU_26";
    lf26.masks = {mask(moved({{8, {0, -6, 0}}, {57, {0, -4, 1}}, {66, {0, -4, 0}}}), 20),
                  mask(moved({{8, {0, -9, 0}}, {57, {0, -6, 1}}, {66, {0, -6, 0}}}), 21)};
    mouth.classes = {lf12, lf26};
    PersonaComponent brow;
    brow.component = "left_brow";
    PersonaClass up;
    up.label = "UFAU_1";
    up.masks = {mask(moved({{22, {0, 3, 0}}, {23, {0, 3, 0}}}), 30)};
    brow.classes = {up};
    persona.components = {mouth, brow};

    keys.modelIdentity = persona.modelIdentity;
    keys.personaPath = "actor.persona.json";
    keys.personaIdentity = personaIdentity(persona);
    keys.trackPath = "user.track.json";
    keys.video = "user.avi";
    keys.fps = 25;
    keys.components = kComponents;
    keys.neutral.rule = "first-second";
    keys.neutral.frames = {0, 1};
    for (int i = 0; i < 12; ++i) {
      DrivenFrame f;
      f.index = i;
      f.time = i / 25.0;
      f.tracked = i != 7;
      if (f.tracked)
        for (const auto& name : kComponents) {
          DrivenComponent c;
          c.component = name;
          if (name == "mouth" || name == "right_eye") {
            c.kind = Interpretation::Kind::Simple;
            c.label = name == "mouth" ? (i < 5 || i > 7 ? "LFAU_26" : "LFAU_12") : "UFAU_43";
            c.score = 0.25 + 0.01 * i;
          }
          f.components.push_back(c);
        }
      keys.frames.push_back(f);
    }
    auto match = [&](int frame, std::size_t k, const std::string& label, int m) {
      DrivenComponent& c = keys.frames[static_cast<std::size_t>(frame)].components[k];
      c.kind = Interpretation::Kind::Simple;
      c.label = c.matchedClass = label;
      c.maskIndex = m;
      c.distance = 0.5;
      const PersonaMask& pm = persona.find(kComponents[k])->find(label)->masks[m];
      c.mask = pm.vertices;
      c.source = pm.source;
    };
    match(2, 0, "LFAU_26", 0);
    match(6, 0, "LFAU_12", 1);
    match(9, 0, "LFAU_26", 1);
    match(4, 4, "UFAU_1", 0);
  }
};

double maxDiff(const Points3& a, const Points3& b) {
  double d = 0;
  for (std::size_t i = 0; i < a.size(); ++i) d = std::max(d, (a[i] - b[i]).norm());
  return d;
}

// The JSON of a written .gltf or .glb (the GLB's JSON chunk).
nlohmann::json gltfJson(const std::string& bytes, bool binary) {
  if (!binary) return nlohmann::json::parse(bytes);
  std::uint32_t magic = 0, length = 0, chunk = 0, type = 0;
  std::memcpy(&magic, bytes.data(), 4);
  std::memcpy(&length, bytes.data() + 8, 4);
  std::memcpy(&chunk, bytes.data() + 12, 4);
  std::memcpy(&type, bytes.data() + 16, 4);
  if (magic != 0x46546C67 || length != bytes.size() || type != 0x4E4F534A) return {};
  return nlohmann::json::parse(bytes.substr(20, chunk));
}
}  // namespace

class TestExport : public QObject {
  Q_OBJECT

 private slots:
  void keyframesReadBack() {
    const Fixture fx;
    const std::string text = serializeKeyframes(fx.keys);
    const DriveResult back = parseKeyframes(text, "k.json");
    QCOMPARE(back.frames.size(), fx.keys.frames.size());
    QCOMPARE(back.keyframeCount(), 4);
    QCOMPARE(back.personaIdentity, personaIdentity(fx.persona));
    QCOMPARE(back.fps, 25.0);
    QVERIFY(!back.frames[7].tracked);
    QCOMPARE(back.frames[3].components[1].label, std::string("UFAU_43"));
    // The file holds what the dense output and its CSV need: both come back the same.
    QVERIFY(serializeKeyframes(back) == text);
    for (int blend : {0, 3})
      QVERIFY(denseCsv(back, densify(back, fx.persona, blend)) ==
              denseCsv(fx.keys, densify(fx.keys, fx.persona, blend)));
    checkSamePersona(back, fx.persona, "k.json", "p.json");

    // Another Persona (one mask more), a truncated file, a file of the first format revision.
    Persona other = fx.persona;
    other.components[1].classes[0].masks.push_back(other.components[1].classes[0].masks[0]);
    expectError([&] { checkSamePersona(back, other, "k.json", "p.json"); }, "k.json",
                "another Persona");
    expectError([&] { parseKeyframes(text.substr(0, text.size() / 2), "k.json"); }, "k.json",
                "truncated");
    auto j = nlohmann::json::parse(text);
    j.erase("frames");
    expectError([&] { parseKeyframes(j.dump(), "old.json"); }, "old.json", "drive again");
    j = nlohmann::json::parse(text);
    j["keyframes"][1]["components"][0]["mask"].erase(3);
    expectError([&] { parseKeyframes(j.dump(), "k.json"); }, "keyframes[1].components[0].mask",
                "expected 95 vertices");
    j = nlohmann::json::parse(text);
    j["keyframes"][0]["frame"] = 7;  // untracked
    expectError([&] { parseKeyframes(j.dump(), "k.json"); }, "keyframes[0].frame");

    // The user's smoothing window comes back; a file from before it was recorded was driven
    // unsmoothed; an even window is refused naming the field.
    DriveResult smoothed = fx.keys;
    smoothed.smoothWindow = 5;
    QCOMPARE(parseKeyframes(serializeKeyframes(smoothed), "k.json").smoothWindow, 5);
    j = nlohmann::json::parse(serializeKeyframes(smoothed));
    j.erase("smooth");
    QCOMPARE(parseKeyframes(j.dump(), "old.json").smoothWindow, 1);
    j["smooth"] = 4;
    expectError([&] { parseKeyframes(j.dump(), "k.json"); }, "smooth", "odd");

    // The track corrections a drive applied come back; none when it applied none; a bad one
    // is refused naming the file, the key and the field.
    QVERIFY(!parseKeyframes(serializeKeyframes(fx.keys), "k.json").corrections);
    DriveResult corrected = fx.keys;
    TrackCorrections c;
    c.falloff = 4;
    c.points.push_back({0, 2, 48, Point2(101.5, 80.25), "tester", "2026-12-15T12:00:00Z"});
    corrected.corrections = c;
    const DriveResult again = parseKeyframes(serializeKeyframes(corrected), "k.json");
    QVERIFY(again.corrections);
    QCOMPARE(again.corrections->falloff, 4);
    QCOMPARE(again.corrections->points.size(), std::size_t(1));
    QCOMPARE(again.corrections->points[0].point, 48);
    QCOMPARE(again.corrections->points[0].position, Point2(101.5, 80.25));
    QCOMPARE(again.corrections->points[0].author, std::string("tester"));
    j = nlohmann::json::parse(serializeKeyframes(corrected));
    j["user"]["corrections"]["points"][0]["point"] = 68;
    expectError([&] { parseKeyframes(j.dump(), "k.json"); }, "k.json: user.corrections",
                "points[0].point");
  }

  void denseWeightsMakeTheDenseMasks() {
    const Fixture fx;
    for (int blend : {0, 5}) {
      const DenseWeights w = denseWeights(fx.keys, blend);
      const auto dense = densify(fx.keys, fx.persona, blend);
      for (std::size_t i = 0; i < dense.size(); ++i)
        for (std::size_t k = 0; k < kComponents.size(); ++k) {
          double sum = 0;
          Points3 m(95, Point3::Zero());
          for (const auto& kw : w[i][k]) {
            sum += kw.weight;
            for (std::size_t v = 0; v < 95; ++v)
              m[v] += kw.weight * fx.keys.frames[kw.frame].components[k].mask[v];
          }
          if (w[i][k].empty()) {
            QVERIFY(k == 1 || k == 2 || k == 3);  // no keyframes: the neutral
            continue;
          }
          QVERIFY(std::abs(sum - 1) < 1e-12);
          QVERIFY(maxDiff(m, dense[i].components[k].mask) < 1e-12);
        }
    }
    // Without blending, frame 4 lies between mouth keyframes 2 and 6: weights 1/2, 1/2.
    const DenseWeights w = denseWeights(fx.keys);
    QCOMPARE(w[4][0].size(), std::size_t(2));
    QCOMPARE(w[4][0][0].frame, std::size_t(2));
    QVERIFY(std::abs(w[4][0][0].weight - 0.5) < 1e-12);
  }

  void personaMaskTargetsReproduceTheDenseFaces() {
    const Fixture fx;
    const StandardMaskDeformer mesh(fx.persona.neutral.mask);
    for (int blend : {0, 3}) {
      KeyframeSceneOptions o;
      o.blendWindow = blend;
      const KeyframeScene ks = keyframeScene(fx.keys, fx.persona, mesh, o);
      const GltfScene& s = ks.scene;
      QCOMPARE(s.positions.size(), std::size_t(95));
      QCOMPARE(s.triangles.size(), MaskTopology::standard().triangles().size());
      QCOMPARE(s.targets.size(), std::size_t(4));  // the masks the keyframes use
      QCOMPARE(ks.maskTargets[0].component, std::string("mouth"));
      QCOMPARE(s.animations.size(), std::size_t(1));
      const GltfAnimation& a = s.animations[0];
      QCOMPARE(a.times.size(), std::size_t(12));
      QVERIFY(std::abs(a.times[11] - 11 / 25.0) < 1e-12);
      const auto dense = densify(fx.keys, fx.persona, blend);
      for (std::size_t i = 0; i < dense.size(); ++i) {
        Points3 p = s.positions;
        for (std::size_t t = 0; t < s.targets.size(); ++t)
          for (std::size_t v = 0; v < p.size(); ++v)
            p[v] += a.weights[i][t] * s.targets[t].positions[v];
        const Points3 expect = mesh.deform(dense[i].face);
        for (std::size_t v = 0; v < p.size(); ++v) p[v] *= 1000.0;  // back to mm
        QVERIFY2(maxDiff(p, expect) < 1e-9, qPrintable(QString::number(maxDiff(p, expect))));
      }
      if (blend == 0) {
        // One-hot at a keyframe: frame 9 is LFAU_26 mask 1 alone (the brow holds its only key).
        int ones = 0;
        for (double w : a.weights[9]) ones += std::abs(w - 1) < 1e-12;
        QCOMPARE(ones, 2);
      }
    }
    KeyframeSceneOptions all;
    all.allMasks = true;
    QCOMPARE(keyframeScene(fx.keys, fx.persona, mesh, all).scene.targets.size(), std::size_t(5));
  }

  void perFrameTargets() {
    const Fixture fx;
    const StandardMaskDeformer mesh(fx.persona.neutral.mask);
    KeyframeSceneOptions o;
    o.mode = MorphMode::PerFrame;
    const KeyframeScene ks = keyframeScene(fx.keys, fx.persona, mesh, o);
    QCOMPARE(ks.scene.targets.size(), std::size_t(12));
    const auto dense = densify(fx.keys, fx.persona);
    for (std::size_t i = 0; i < dense.size(); ++i) {
      Points3 p = ks.scene.positions;
      for (std::size_t v = 0; v < p.size(); ++v)
        p[v] = (p[v] + ks.scene.targets[i].positions[v]) * 1000.0;
      QVERIFY(maxDiff(p, mesh.deform(dense[i].face)) < 1e-9);
      QCOMPARE(ks.scene.animations[0].weights[i][i], 1.0);
    }
  }

  void gltfAccessors() {
    const Fixture fx;
    const StandardMaskDeformer mesh(fx.persona.neutral.mask);
    const KeyframeScene ks = keyframeScene(fx.keys, fx.persona, mesh, {});
    for (bool binary : {false, true}) {
      const std::string bytes =
          serializeGltf(ks.scene, binary ? GltfContainer::Binary : GltfContainer::Text);
      const nlohmann::json j = gltfJson(bytes, binary);
      QVERIFY(!j.is_null());
      QCOMPARE(j["asset"]["version"].get<std::string>(), std::string("2.0"));
      const auto& acc = j["accessors"];
      const auto& prim = j["meshes"][0]["primitives"][0];
      QCOMPARE(acc[prim["attributes"]["POSITION"].get<int>()]["count"].get<int>(), 95);
      QCOMPARE(acc[prim["indices"].get<int>()]["count"].get<std::size_t>(),
               3 * MaskTopology::standard().triangles().size());
      QCOMPARE(prim["targets"].size(), std::size_t(4));
      QCOMPARE(j["meshes"][0]["extras"]["targetNames"].size(), std::size_t(4));
      QCOMPARE(acc[prim["targets"][3]["POSITION"].get<int>()]["count"].get<int>(), 95);
      const auto& sampler = j["animations"][0]["samplers"][0];
      QCOMPARE(acc[sampler["input"].get<int>()]["count"].get<int>(), 12);
      QCOMPARE(acc[sampler["output"].get<int>()]["count"].get<int>(), 12 * 4);
      QCOMPARE(j["animations"][0]["channels"][0]["target"]["path"].get<std::string>(),
               std::string("weights"));
      if (!binary) QVERIFY(j["buffers"][0]["uri"].get<std::string>().rfind("data:", 0) == 0);
    }
    // Inconsistent scenes are refused before anything is written.
    GltfScene bad = ks.scene;
    bad.triangles[0][1] = 95;
    expectError([&] { serializeGltf(bad, GltfContainer::Binary); }, "names vertex 95");
    bad = ks.scene;
    bad.animations[0].times[5] = bad.animations[0].times[4];
    expectError([&] { serializeGltf(bad, GltfContainer::Binary); }, "not increasing");
    expectError([&] { gltfContainerFor("x.obj"); }, ".gltf or .glb");
  }

  void fapsOfKnownDisplacements() {
    const Points3 k0 = MaskTopology::standard().neutral();
    const Fapu f = fapuOf(k0);
    QVERIFY(f.es0 > 40 && f.es0 < 90);  // a face's pupil distance, mm
    QVERIFY(f.mw0 > 30 && f.mw0 < 80);
    QVERIFY(f.irisd0 > 0 && f.mns0 > 0 && f.ens0 > 0);
    // The jaw 100 MNS units down, the left mouth corner 50 MW units to the face's left, the
    // left inner brow 200 ENS units up.
    const double mns = f.mns0 / 1024, mw = f.mw0 / 1024, ens = f.ens0 / 1024;
    Points3 face = k0;
    face[8].y() -= 100 * mns;
    face[54].x() += 50 * mw;
    face[22].y() += 200 * ens;
    const std::vector<int> v = fapValues(face, k0, f);
    const auto& defs = supportedFaps();
    for (std::size_t i = 0; i < defs.size(); ++i) {
      int expect = 0;
      if (defs[i].number == 3) expect = 100;
      if (defs[i].number == 53) expect = 50;
      if (defs[i].number == 31) expect = 200;
      QVERIFY2(v[i] == expect, qPrintable(QString("FAP %1: %2").arg(defs[i].number).arg(v[i])));
    }
    // A face whose mouth corners swap sides has no mouth width.
    Points3 flipped = k0;
    std::swap(flipped[48], flipped[54]);
    expectError([&] { fapuOf(flipped); }, "MW0");
    // The file: header, comments, then two lines per frame.
    const Fixture fx;
    const std::string text =
        serializeFap(densify(fx.keys, fx.persona), fx.persona.neutral.mask, 25, "user take");
    QVERIFY(text.rfind("2.1 user_take 25 12\n", 0) == 0);
    int lines = 0, comments = 0;
    for (std::size_t p = 0; p < text.size(); p = text.find('\n', p) + 1) {
      ++lines;
      comments += text[p] == '#';
    }
    QCOMPARE(lines - comments, 1 + 2 * 12);
    QCOMPARE(fapFrameRate(fx.keys), 25.0);
    DriveResult noRate = fx.keys;
    noRate.fps = 0;
    QVERIFY(std::abs(fapFrameRate(noRate) - 25.0) < 1e-9);
  }
};

QTEST_GUILESS_MAIN(TestExport)
#include "test_export.moc"
