// The persona layer: building a Persona from a track, pruning, the Persona file, driving it
// from a user's track, keyframes and the dense output. Data: parametric landmark subjects
// (learn/synthetic.h) with full masks, so the model stores depth samples.
#include <QtTest>
#include <nlohmann/json.hpp>
#include <set>
#include <sstream>

#include "common/parametric_model.h"
#include "common/subject_frames.h"
#include "persona/core/error.h"
#include "persona/geometry/hausdorff.h"
#include "persona/learn/synthetic.h"
#include "persona/learn/training.h"
#include "persona/mask/mask_topology.h"
#include "persona/persona/build.h"
#include "persona/persona/drive.h"
#include "support/test_support.h"

using namespace persona;
using persona::test::expectError;

namespace {
// A track of a subject's scans, one per frame (its first neutral first), as image pixels.
Track subjectTrack(const std::vector<ScanResult>& scans, int subject, int neutralFrames = 1) {
  const std::vector<const ScanResult*> own = subjectScansNeutralFirst(scans, subject);
  Track t;
  t.tracker = "test";
  t.video.path = "subject" + std::to_string(subject) + ".avi";
  t.video.fps = 30;
  FaceTrack f;
  f.label = "person";
  int i = 0;
  auto add = [&](const ScanResult& s) {
    TrackFrame tf;
    tf.index = i;
    tf.time = i / 30.0;
    ++i;
    tf.success = true;
    tf.confidence = 1;
    tf.points = persona::test::scanPixels(s);
    f.frames.push_back(std::move(tf));
  };
  for (int n = 1; n < neutralFrames; ++n) add(*own.front());
  for (const auto* s : own) add(*s);
  t.faces.push_back(std::move(f));
  return t;
}

PersonaMask maskAt(const Points3& v, int frame) {
  PersonaMask m;
  m.vertices = v;
  m.source.frame = frame;
  return m;
}
}  // namespace

class TestPersona : public QObject {
  Q_OBJECT
  std::vector<ScanResult> scans_;
  Model model_;
  std::unique_ptr<FrameClassifier> fc_;
  int actor_ = 0, user_ = 0;

  BuildOptions buildOptions() const {
    BuildOptions o;
    o.neutral = NeutralChoice::parse("0");
    o.trackPath = "actor.track.json";
    // The test track jumps to another scan every frame, and the tests check each mask
    // against its own frame's points: no temporal smoothing (buildSmoothsPoints checks it).
    o.smoothWindow = 1;
    o.mergePruned = false;  // likewise: kept masks stay their frame's (merging is tested below)
    o.depthSubjects = 1;    // one scan's Δz per mask (depthSubjectsAverage tests several)
    return o;
  }

 private slots:
  void initTestCase() {
    scans_ = persona::test::parametricScans(true);
    model_ = persona::test::parametricModel(scans_);
    fc_ = std::make_unique<FrameClassifier>(model_);
    QVERIFY(model_.provenance.testSubjects.size() >= 2);
    actor_ = std::stoi(model_.provenance.testSubjects[0].substr(2));
    user_ = std::stoi(model_.provenance.testSubjects[1].substr(2));
  }

  void modelStoresDepthSamples() {
    QVERIFY(!model_.depthSamples.empty());
    const int vertices = MaskTopology::standard().vertexCount();
    bool nonZero = false;
    for (const auto& d : model_.depthSamples) {
      QCOMPARE(static_cast<int>(d.dz.size()), vertices);
      QCOMPARE(d.mouthPca.size(),
               static_cast<Eigen::Index>(model_.find("mouth")->pca.dimensions()));
      // Held-out subjects give no depth sample.
      QVERIFY(d.subject != actor_ && d.subject != user_);
      for (double z : d.dz) nonZero = nonZero || std::abs(z) > 1e-3;
    }
    QVERIFY(nonZero);
    // Round trip, identity, and files written before depth samples still read.
    const Model back = parseModel(serializeModel(model_), "m.json");
    QCOMPARE(back.depthSamples.size(), model_.depthSamples.size());
    QCOMPARE(back.depthSamples[5].dz, model_.depthSamples[5].dz);
    QCOMPARE(modelIdentity(back), modelIdentity(model_));
    auto j = nlohmann::json::parse(serializeModel(model_));
    j.erase("depth_samples");
    const Model old = parseModel(j.dump(), "old.json");
    QVERIFY(old.depthSamples.empty());
    QVERIFY(modelIdentity(old) != modelIdentity(model_));
  }

  void buildConstructsMasks() {
    const Track t = subjectTrack(scans_, actor_);
    const BuildResult r = buildPersona(*fc_, t, buildOptions());
    const Persona& p = r.persona;
    QCOMPARE(p.modelIdentity, modelIdentity(model_));
    QCOMPARE(p.framesTotal, static_cast<int>(t.faces[0].frames.size()));
    QVERIFY(p.framesUsed > p.framesTotal / 2);
    QCOMPARE(p.components.size(), model_.components.size());
    const MaskTopology& k0 = MaskTopology::standard();
    const MaskBuilder mb(model_);
    const PersonaComponent* mouth = p.find("mouth");
    QVERIFY(mouth && mouth->classes.size() >= 5);
    bool depthApplied = false;
    for (const auto& c : p.components)
      for (const auto& k : c.classes) {
        QVERIFY(!k.masks.empty());
        for (const auto& m : k.masks) {
          QCOMPARE(static_cast<int>(m.vertices.size()), k0.vertexCount());
          const TrackFrame* f = t.faces[0].find(m.source.frame);
          QVERIFY(f);
          // x, y: the tracked points registered, and the derivation rules.
          const Points2 xy = k0.derive2D(toReferenceFrame(f->points, model_.reference));
          for (int v = 0; v < k0.vertexCount(); ++v)
            QVERIFY((m.vertices[v].head<2>() - xy[v]).norm() < 1e-9);
          for (int v = 0; v < k0.vertexCount(); ++v) {
            const double dz = m.vertices[v].z() - k0.neutral()[v].z();
            if (c.component != "mouth" || !mb.lowerFaceVertices()[v])
              QCOMPARE(dz, 0.0);  // upper face: K0's z
            depthApplied = depthApplied || std::abs(dz) > 1e-3;
          }
          QCOMPARE(m.depthScan.empty(), c.component != "mouth");
        }
        // One database subject per class (depth does not flicker).
        if (c.component == "mouth") QVERIFY2(k.depthSubject != "mixed", k.label.c_str());
      }
    QVERIFY(depthApplied);
    // Δz comes from a depth sample of the frame's principal class.
    for (const auto& k : mouth->classes)
      for (const auto& m : k.masks) {
        const auto it = std::find_if(model_.depthSamples.begin(), model_.depthSamples.end(),
                                     [&](const DepthSample& d) { return d.scan == m.depthScan; });
        QVERIFY(it != model_.depthSamples.end());
        const std::string c1 = k.label.substr(0, k.label.find('/'));
        QCOMPARE(componentLabel(component(ComponentId::Mouth), it->className, ClassMapping::Action),
                 c1);
      }
  }

  void perFrameDepthPolicy() {
    BuildOptions o = buildOptions();
    o.depth = DepthPolicy::NearestScan;
    const Persona p = buildPersona(*fc_, subjectTrack(scans_, actor_), o).persona;
    QCOMPARE(p.depthPolicy, std::string("nearest-scan"));
    QVERIFY(p.find("mouth")->classes.size() >= 5);
  }

  void depthSubjectsAverage() {
    BuildOptions o = buildOptions();
    o.depthSubjects = 3;
    const Track t = subjectTrack(scans_, actor_);
    const Persona p = buildPersona(*fc_, t, o).persona;
    QCOMPARE(p.depthSubjects, 3);
    const MaskBuilder mb(model_);
    const MaskTopology& k0 = MaskTopology::standard();
    int averaged = 0;
    for (const auto& k : p.find("mouth")->classes) {
      const std::string c1 = k.label.substr(0, k.label.find('/'));
      for (const auto& m : k.masks) {
        // The stems of the samples averaged, each of the frame's class and its own subject.
        std::vector<const DepthSample*> used;
        std::set<int> subjects;
        std::stringstream stems(m.depthScan);
        for (std::string stem; std::getline(stems, stem, '+');) {
          const auto it = std::find_if(model_.depthSamples.begin(), model_.depthSamples.end(),
                                       [&](const DepthSample& d) { return d.scan == stem; });
          QVERIFY2(it != model_.depthSamples.end(), stem.c_str());
          QCOMPARE(
              componentLabel(component(ComponentId::Mouth), it->className, ClassMapping::Action),
              c1);
          QVERIFY(subjects.insert(it->subject).second);
          used.push_back(&*it);
        }
        QVERIFY(!used.empty() && used.size() <= 3);
        averaged += used.size() > 1;
        for (int v = 0; v < k0.vertexCount(); ++v) {
          double mean = 0;
          for (const DepthSample* d : used) mean += mb.lowerFaceVertices()[v] ? d->dz[v] : 0.0;
          mean /= static_cast<double>(used.size());
          QVERIFY(std::abs(m.vertices[v].z() - k0.neutral()[v].z() - mean) < 1e-9);
        }
      }
    }
    QVERIFY(averaged > 0);
    // Recorded, and read back; one subject writes no key (older files' bytes stay).
    const std::string text = serializePersona(p);
    QCOMPARE(nlohmann::json::parse(text).value("depth_subjects", 0), 3);
    QCOMPARE(parsePersona(text, "p.json").depthSubjects, 3);
    const Persona one = buildPersona(*fc_, t, buildOptions()).persona;
    QVERIFY(!nlohmann::json::parse(serializePersona(one)).contains("depth_subjects"));
    o.depthSubjects = 0;
    QVERIFY_THROWS_EXCEPTION(InvalidArgument, buildPersona(*fc_, t, o));
  }

  void pruningRemovesDuplicatesKeepsDistinct() {
    const Points3 base = MaskTopology::standard().neutral();
    auto shifted = [&](double dx) {
      Points3 m = base;
      for (auto& p : m) p.x() += dx;
      return m;
    };
    PersonaComponent c;
    c.component = "mouth";
    PersonaClass k;
    k.label = "LFAU_12";
    k.masks = {maskAt(base, 0), maskAt(base, 1), maskAt(shifted(3.0), 2), maskAt(shifted(0.25), 3)};
    c.classes.push_back(k);
    // l3 = 0.5 mm: the duplicate (frame 1) and the near one (frame 3, MHD 0.25) go, the
    // distinct one (MHD 3) stays.
    PersonaComponent dry = c;
    const auto would = pruneComponent(dry, 0.5, true);
    QCOMPARE(would.size(), std::size_t(2));
    QCOMPARE(dry.classes[0].masks.size(), std::size_t(4));  // dry run changes nothing
    const auto removed = pruneComponent(c, 0.5);
    QCOMPARE(removed.size(), std::size_t(2));
    QCOMPARE(removed[0].source.frame, 1);
    QCOMPARE(removed[0].keptSource.frame, 0);
    QCOMPARE(removed[0].distance, 0.0);
    QCOMPARE(removed[1].source.frame, 3);
    QCOMPARE(c.classes[0].masks.size(), std::size_t(2));
    QCOMPARE(c.classes[0].masks[1].source.frame, 2);
    QCOMPARE(c.classes[0].pruned, 2);
    QVERIFY(c.classes[0].masks[0].vertices == base);  // without merge: the kept frame's mask
    QVERIFY(c.classes[0].masks[1].vertices == shifted(3.0));
    // Merging: the kept mask of frame 0 becomes the mean of frames 0, 1 and 3 (x + 0.25/3);
    // the distinct mask of frame 2 has no member and stays as it was.
    PersonaComponent merged = dry;
    QCOMPARE(pruneComponent(merged, 0.5, false, true).size(), std::size_t(2));
    QCOMPARE(merged.classes[0].masks.size(), std::size_t(2));
    QCOMPARE(merged.classes[0].masks[0].source.frame, 0);
    for (std::size_t v = 0; v < base.size(); ++v) {
      QVERIFY(std::abs(merged.classes[0].masks[0].vertices[v].x() - (base[v].x() + 0.25 / 3)) <
              1e-12);
      QCOMPARE(merged.classes[0].masks[0].vertices[v].y(), base[v].y());
    }
    QVERIFY(merged.classes[0].masks[1].vertices == shifted(3.0));
  }

  void buildSmoothsPoints() {
    // smoothWindow 3: a mask's x, y are those of the mean of its frame's and its two
    // neighbours' registered points; at the ends of a run of tracked frames the window
    // shrinks symmetrically (the first frame keeps its own points).
    Track t = subjectTrack(scans_, actor_);
    BuildOptions o = buildOptions();
    o.smoothWindow = 3;
    o.prune = false;
    const Persona p = buildPersona(*fc_, t, o).persona;
    const auto& frames = t.faces[0].frames;
    const MaskTopology& k0 = MaskTopology::standard();
    int checked = 0;
    for (const auto& c : p.components)
      for (const auto& k : c.classes)
        for (const auto& m : k.masks) {
          const int f = m.source.frame;
          Points2 mean(ibug::kCount, Point2::Zero());
          const int lo = f == 0 ? 0 : f - 1,
                    hi = f == 0 ? 0 : std::min<int>(f + 1, frames.size() - 1);
          const int r = std::min(f - lo, hi - f);
          for (int g = f - r; g <= f + r; ++g) {
            const Points2 reg = toReferenceFrame(frames[g].points, model_.reference);
            for (int i = 0; i < ibug::kCount; ++i) mean[i] += reg[i] / (2.0 * r + 1);
          }
          const Points2 xy = k0.derive2D(mean);
          for (int v = 0; v < k0.vertexCount(); ++v)
            QVERIFY((m.vertices[v].head<2>() - xy[v]).norm() < 1e-9);
          ++checked;
        }
    QVERIFY(checked > 20);
    o.smoothWindow = 4;
    expectError([&] { buildPersona(*fc_, t, o); }, "smoothWindow", "odd");
  }

  void pruningBoundary() {
    // Two masks 0.5 mm apart (exactly representable): at l3 = 0.5 the distance is not below
    // l3 and both stay; just above, the second goes.
    const Points3 base = MaskTopology::standard().neutral();
    Points3 other = base;
    for (auto& p : other) p.y() += 0.5;
    auto make = [&] {
      PersonaComponent c;
      c.component = "right_eye";
      PersonaClass k;
      k.label = "UFAU_43";
      k.masks = {maskAt(base, 0), maskAt(other, 1)};
      c.classes.push_back(k);
      return c;
    };
    std::vector<int> vs = componentVertices(component(ComponentId::RightEye));
    Points3 a, b;
    for (int v : vs) a.push_back(base[v]), b.push_back(other[v]);
    const double d = modifiedHausdorff(a, b);
    QVERIFY(std::abs(d - 0.5) < 1e-12);
    PersonaComponent at = make();
    QCOMPARE(pruneComponent(at, d).size(), std::size_t(0));
    PersonaComponent above = make();
    QCOMPARE(pruneComponent(above, std::nextafter(d, 1.0)).size(), std::size_t(1));
    // The fraction form: l3 = fraction × reference distance, recorded in the Persona.
    Persona p;
    p.components.push_back(make());
    p.components[0].referenceDistance = 10.0;
    QCOMPARE(prunePersona(p, 0.06).size(), std::size_t(1));
    QVERIFY(p.prune.applied);
    QCOMPARE(p.prune.l3Fraction, 0.06);
    expectError([&] { prunePersona(p, 0.0); }, "l3: must be a positive fraction");
  }

  void personaFileRoundTripAndDeterminism() {
    const Track t = subjectTrack(scans_, actor_);
    const std::string a = serializePersona(buildPersona(*fc_, t, buildOptions()).persona);
    const std::string b = serializePersona(buildPersona(*fc_, t, buildOptions()).persona);
    QVERIFY(a == b);
    const Persona p = parsePersona(a, "p.json");
    QVERIFY(serializePersona(p) == a);
    QCOMPARE(p.neutral.rule, std::string("frame"));
    QCOMPARE(p.neutral.frames, std::vector<int>{0});
    const auto j = nlohmann::json::parse(a);
    QCOMPARE(j["format"].get<std::string>(), std::string("persona-persona"));
    QVERIFY(j["components"][0]["classes"][0]["statistics"].contains("mean_score"));
  }

  void badPersonaFiles() {
    const std::string text =
        serializePersona(buildPersona(*fc_, subjectTrack(scans_, actor_), buildOptions()).persona);
    auto j = nlohmann::json::parse(text);
    j["version"] = 2;
    try {
      parsePersona(j.dump(), "newer.json");
      QFAIL("a newer version must be refused");
    } catch (const VersionError& e) {
      QVERIFY(std::string(e.what()).find("newer.json") != std::string::npos);
    }
    expectError([&] { parsePersona(text.substr(0, text.size() / 2), "cut.json"); }, "cut.json",
                "truncated");
    j = nlohmann::json::parse(text);
    j["components"][0]["classes"][0]["masks"] = nlohmann::json::array();
    expectError([&] { parsePersona(j.dump(), "e.json"); }, "e.json", "empty class");
    j = nlohmann::json::parse(text);
    j["components"][0]["classes"][0]["masks"][0]["vertices"].erase(0);
    expectError([&] { parsePersona(j.dump(), "v.json"); }, "v.json", "expected 95 vertices");
  }

  void neutralWarnings() {
    // A first second that holds expressions: a warning naming the frames and the spread.
    Track moving = subjectTrack(scans_, actor_, 30);  // 30 fps: the first second is the neutral
    for (int f = 10; f <= 14; ++f)                    // ... but frames 10-14 open the mouth wide
      for (int i = 48; i < 68; ++i) moving.faces[0].frames[f].points[i].y() += i >= 55 ? 40 : 0;
    const NeutralEstimate e = estimateNeutral(moving.faces[0], model_.reference, NeutralChoice{});
    QCOMPARE(e.info.rule, std::string("first-second"));
    QCOMPARE(e.info.frames.size(), std::size_t(30));
    QCOMPARE(e.unsteadyFrames, (std::vector<int>{10, 11, 12, 13, 14}));
    QVERIFY(e.spread > 5.0);
    QVERIFY2(e.warning.find("frames 10-14") != std::string::npos &&
                 e.warning.find("%") != std::string::npos,
             e.warning.c_str());
    // A held neutral: the median is that neutral and no warning.
    const Track still = subjectTrack(scans_, actor_, 30);
    const NeutralEstimate s = estimateNeutral(still.faces[0], model_.reference, NeutralChoice{});
    QVERIFY2(s.warning.empty(), s.warning.c_str());
    const Points2 first = toReferenceFrame(still.faces[0].frames[0].points, model_.reference);
    for (int i = 0; i < ibug::kCount; ++i) QVERIFY((s.info.points[i] - first[i]).norm() < 1e-9);
    expectError(
        [&] { estimateNeutral(still.faces[0], model_.reference, NeutralChoice::parse("9999")); },
        "9999");
    expectError([&] { NeutralChoice::parse("sometimes"); }, "neutral: must be");
    QVERIFY(NeutralChoice::parse("auto").kind == NeutralChoice::Kind::Auto);  // a rule now
  }

  void driveChoosesMasksOfTheClass() {
    const Persona p = buildPersona(*fc_, subjectTrack(scans_, actor_), buildOptions()).persona;
    const Track ut = subjectTrack(scans_, user_, 30);
    DriveOptions o;
    const DriveResult r = drive(*fc_, p, ut, o);
    QCOMPARE(r.frames.size(), ut.faces[0].frames.size());
    QVERIFY(r.keyframeCount() > static_cast<int>(r.frames.size()) / 2);
    int fallbacks = 0;
    for (const auto& f : r.frames)
      for (const auto& c : f.components) {
        if (c.kind == Interpretation::Kind::Unknown) {
          QVERIFY(!c.matched() && c.userMask.empty());
          continue;
        }
        QCOMPARE(c.userMask.size(), std::size_t(95));
        if (!c.matched()) {
          // Nothing matched: neither the class nor (composite) its simple c1 is in the Persona.
          QVERIFY(!p.find(c.component)->find(c.label));
          continue;
        }
        QCOMPARE(c.mask.size(), std::size_t(95));
        const PersonaClass* pc = p.find(c.component)->find(c.matchedClass);
        QVERIFY(pc);
        if (c.fallback) {
          ++fallbacks;
          QVERIFY(c.kind == Interpretation::Kind::Composite);
          QVERIFY(!p.find(c.component)->find(c.label));
          QCOMPARE(c.matchedClass, c.label.substr(0, c.label.find('/')));
        } else {
          QCOMPARE(c.matchedClass, c.label);
        }
        QCOMPARE(c.source.frame, pc->masks[c.maskIndex].source.frame);
      }
    Q_UNUSED(fallbacks);
    // Same inputs: byte-identical keyframes.
    QVERIFY(serializeKeyframes(r) == serializeKeyframes(drive(*fc_, p, ut, o)));
    // A Persona of another model is refused.
    Persona other = p;
    other.modelIdentity = "fnv1a64:0000000000000000";
    o.personaPath = "other.persona.json";
    expectError([&] { drive(*fc_, other, ut, o); }, "other.persona.json", "another model");
  }

  void drivePreferredMaskWinsTies() {
    // Every mask of every class duplicated under another frame number (identical vertices, so
    // the user's distances tie): without a preferred mask the first in frame order is taken;
    // with the duplicate marked preferred, the duplicate (README "Persona curation").
    Persona p = buildPersona(*fc_, subjectTrack(scans_, actor_), buildOptions()).persona;
    for (auto& c : p.components)
      for (auto& k : c.classes) {
        PersonaMask twin = k.masks.front();
        twin.source.frame = 100000 + twin.source.frame;
        k.masks.push_back(twin);  // last in frame order
      }
    const Track ut = subjectTrack(scans_, user_, 30);
    const DriveResult plain = drive(*fc_, p, ut, DriveOptions{});
    for (auto& c : p.components)
      for (auto& k : c.classes) k.preferred = static_cast<int>(k.masks.size()) - 1;
    const DriveResult preferred = drive(*fc_, p, ut, DriveOptions{});
    int ties = 0;
    for (std::size_t f = 0; f < plain.frames.size(); ++f)
      for (std::size_t k = 0; k < plain.frames[f].components.size(); ++k) {
        const auto& a = plain.frames[f].components[k];
        const auto& b = preferred.frames[f].components[k];
        if (!a.matched()) continue;
        const PersonaClass* pc = p.find(a.component)->find(a.matchedClass);
        const int twin = static_cast<int>(pc->masks.size()) - 1;
        QCOMPARE(b.distance, a.distance);
        if (a.maskIndex == 0) {  // its twin ties with it
          ++ties;
          QCOMPARE(b.maskIndex, twin);
        } else {
          QCOMPARE(b.maskIndex, a.maskIndex);
        }
        QVERIFY(a.maskIndex != twin);
      }
    QVERIFY(ties > 0);
  }

  void driveSelfMatchesOwnFrames() {
    // Driving a Persona with the actor's own track (no pruning), smoothed as the Persona was
    // built (none, then 3 frames): each keyframe's mask is the one built from that very frame
    // (MHD 0). Driven without the build's smoothing, the points of a track that jumps to
    // another scan every frame no longer find their own masks.
    const Track t = subjectTrack(scans_, actor_);
    for (const int window : {1, 3}) {
      BuildOptions bo = buildOptions();
      bo.prune = false;
      bo.smoothWindow = window;
      const Persona p = buildPersona(*fc_, t, bo).persona;
      DriveOptions o;
      o.neutral = NeutralChoice::parse("0");
      o.smoothWindow = window;
      int checked = 0;
      for (const auto& f : drive(*fc_, p, t, o).frames)
        for (const auto& c : f.components)
          if (c.matched() && !c.fallback) {
            QVERIFY(c.distance < 1e-9);
            QCOMPARE(c.source.frame, f.index);
            ++checked;
          }
      QVERIFY(checked > 50);
      if (window == 1) continue;
      o.smoothWindow = 1;
      double farthest = 0.0;
      for (const auto& f : drive(*fc_, p, t, o).frames)
        for (const auto& c : f.components)
          if (c.matched()) farthest = std::max(farthest, c.distance);
      QVERIFY(farthest > 0.1);
      o.smoothWindow = 2;
      expectError([&] { drive(*fc_, p, t, o); }, "smoothWindow", "odd");
    }
  }

  void denseInterpolatesAndBlends() {
    Persona p;
    p.neutral.mask = MaskTopology::standard().neutral();
    DriveResult r;
    r.components = {"mouth"};
    const Points3 a = MaskTopology::standard().neutral();
    Points3 b = a;
    for (auto& q : b) q.x() += 4.0;
    for (int i = 0; i < 5; ++i) {
      DrivenFrame f;
      f.index = i;
      f.tracked = true;
      DrivenComponent c;
      c.component = "mouth";
      if (i == 0 || i == 4) {
        c.maskIndex = 0;
        c.mask = i == 0 ? a : b;
      }
      f.components.push_back(c);
      r.frames.push_back(f);
    }
    const auto d = densify(r, p);
    QCOMPARE(d.size(), std::size_t(5));
    QVERIFY(d[0].components[0].keyframe && !d[2].components[0].keyframe);
    QVERIFY(std::abs(d[2].components[0].mask[10].x() - (a[10].x() + 2.0)) < 1e-12);
    QVERIFY(std::abs(d[1].components[0].mask[10].x() - (a[10].x() + 1.0)) < 1e-12);
    QCOMPARE(d[3].face.size(), std::size_t(95));
    // A 3-frame window averages neighbours: frame 0 becomes the mean of frames 0 and 1.
    const auto s = densify(r, p, 3);
    QVERIFY(std::abs(s[0].components[0].mask[10].x() - (a[10].x() + 0.5)) < 1e-12);
    QVERIFY(std::abs(s[2].components[0].mask[10].x() - (a[10].x() + 2.0)) < 1e-12);
    // CSV: a header and one row per frame, 95 × 3 vertex columns.
    const std::string csv = denseCsv(r, d);
    QCOMPARE(static_cast<int>(std::count(csv.begin(), csv.end(), '\n')), 6);
    const std::string header = csv.substr(0, csv.find('\n'));
    QCOMPARE(static_cast<int>(std::count(header.begin(), header.end(), ',')), 1 + 3 + 95 * 3);
  }

  void badTracks() {
    Track two = subjectTrack(scans_, actor_);
    two.faces.push_back(two.faces[0]);
    two.faces[1].id = 1;
    BuildOptions o = buildOptions();
    o.trackPath = "two.json";
    expectError([&] { buildPersona(*fc_, two, o); }, "two.json", "choose one of them");
    o.face = 7;
    expectError([&] { buildPersona(*fc_, two, o); }, "no face 7");
    // A model without depth samples cannot give lower-face masks depth.
    Model old = model_;
    old.depthSamples.clear();
    const FrameClassifier ofc(old);
    o.face = 0;
    o.modelPath = "old.json";
    expectError([&] { buildPersona(ofc, two, o); }, "old.json", "depth samples");
  }
};

QTEST_GUILESS_MAIN(TestPersona)
#include "test_persona.moc"
