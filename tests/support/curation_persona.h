#pragma once
// A small hand-made Persona for curation tests: mouth classes LFAU_12 (frames 0, 2, 4, 6),
// LFAU_25 (frames 1, 3) and N (frames 5, 7), left_eye class N (frames 0, 1). Each mask is
// the standard mask with its mouth (or eye) vertices shifted by a per-frame amount, so
// masks differ and pruning has distances to compare.
#include <string>

#include "persona/mask/mask_topology.h"
#include "persona/persona/build.h"
#include "persona/persona/curate.h"
#include "persona/persona/persona.h"

namespace persona::test {

inline PersonaMask curationMask(const std::string& component, int frame, double shift) {
  PersonaMask m;
  m.vertices = MaskTopology::standard().neutral();
  for (int v : componentVertices(*findComponent(component)))
    m.vertices[static_cast<std::size_t>(v)].y() += shift;
  m.source.frame = frame;
  m.source.time = frame / 25.0;
  m.score = 0.5 + 0.01 * frame;
  return m;
}

inline Persona curationPersona(const std::string& video = {}) {
  Persona p;
  p.modelIdentity = "fnv1a64:0000000000000001";
  p.modelPath = "model.json";
  p.trackPath = "actor.track.json";
  p.trackVideo = video;
  p.depthPolicy = "per-class-subject";
  p.framesTotal = p.framesTracked = p.framesUsed = 8;
  p.neutral.rule = "frame";
  p.neutral.frames = {0};
  p.neutral.points.assign(68, Point2::Zero());
  p.neutral.mask = MaskTopology::standard().neutral();
  auto cls = [&](const std::string& component, const std::string& label,
                 std::vector<std::pair<int, double>> masks) {
    PersonaClass k;
    k.label = label;
    k.framesClassified = static_cast<int>(masks.size());
    for (auto [f, s] : masks) {
      k.masks.push_back(curationMask(component, f, s));
      k.masks.back().source.video = video;
    }
    return k;
  };
  PersonaComponent mouth;
  mouth.component = "mouth";
  mouth.referenceDistance = 40.0;
  mouth.classes = {cls("mouth", "LFAU_12", {{0, 0.0}, {2, 0.5}, {4, 3.0}, {6, 3.2}}),
                   cls("mouth", "LFAU_25", {{1, 1.0}, {3, 6.0}}),
                   cls("mouth", "N", {{5, 0.1}, {7, 0.2}})};
  PersonaComponent eye;
  eye.component = "left_eye";
  eye.referenceDistance = 30.0;
  eye.classes = {cls("left_eye", "N", {{0, 0.0}, {1, 0.3}})};
  p.components = {std::move(mouth), std::move(eye)};
  // What a file holds: reading it back gives the same Persona.
  return parsePersona(serializePersona(p), "curation-test-persona");
}

// One curation edit (Prune: l3Fraction).
inline CurationEdit curationEdit(CurationEdit::Op op, std::string component, std::string label,
                                 std::vector<int> masks = {}, std::string target = {},
                                 double l3Fraction = 0.0) {
  CurationEdit e;
  e.op = op;
  e.component = std::move(component);
  e.label = std::move(label);
  e.masks = std::move(masks);
  e.target = std::move(target);
  e.l3Fraction = l3Fraction;
  return e;
}

}  // namespace persona::test
