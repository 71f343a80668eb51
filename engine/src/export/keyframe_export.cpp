#include "persona/export/keyframe_export.h"

#include <map>
#include <tuple>

#include "persona/core/error.h"

namespace persona {

std::string_view toString(MorphMode m) {
  return m == MorphMode::PersonaMasks ? "persona-masks" : "per-frame";
}

MorphMode morphModeFromString(std::string_view s) {
  if (s == "persona-masks") return MorphMode::PersonaMasks;
  if (s == "per-frame") return MorphMode::PerFrame;
  throw InvalidArgument("must be 'persona-masks' or 'per-frame', not '" + std::string(s) + "'", {},
                        -1, "morph");
}

void KeyframeSceneOptions::check() const {
  PERSONA_CHECK_OPTION(blendWindow, blendWindow >= 0, "must be 0 (off) or a number of frames");
  PERSONA_CHECK_OPTION(metresPerUnit, metresPerUnit > 0, "must be positive");
}

namespace {
Points3 scaled(const Points3& ps, double s) {
  Points3 out(ps.size());
  for (std::size_t i = 0; i < ps.size(); ++i) out[i] = ps[i] * s;
  return out;
}

// A target: the deformed mesh minus the rest mesh, positions and normals, in metres.
struct TargetMaker {
  const Points3& rest;  // mm
  const std::vector<Triangle>& triangles;
  double scale;
  Points3 restNormals;
  GltfMorphTarget operator()(std::string name, const Points3& deformed) const {
    GltfMorphTarget t;
    t.name = std::move(name);
    t.positions.resize(rest.size());
    for (std::size_t v = 0; v < rest.size(); ++v) t.positions[v] = (deformed[v] - rest[v]) * scale;
    t.normals = vertexNormals(scaled(deformed, scale), triangles);
    for (std::size_t v = 0; v < rest.size(); ++v) t.normals[v] -= restNormals[v];
    return t;
  }
};
}  // namespace

KeyframeScene keyframeScene(const DriveResult& keys, const Persona& persona,
                            const MeshDeformer& mesh, const KeyframeSceneOptions& o,
                            const Progress& progress) {
  o.check();
  const std::vector<DenseFrame> dense = densify(keys, persona, o.blendWindow);
  if (dense.empty()) throw DataError("the keyframes hold no frames");
  KeyframeScene out;
  out.frames = static_cast<int>(dense.size());
  GltfScene& s = out.scene;
  s.name = mesh.name();
  const Points3& rest = mesh.restPositions();
  s.positions = scaled(rest, o.metresPerUnit);
  s.triangles = mesh.triangles();
  s.normals = vertexNormals(s.positions, s.triangles);
  const TargetMaker target{rest, s.triangles, o.metresPerUnit, s.normals};

  GltfAnimation anim;
  anim.name = "persona keyframes";
  for (std::size_t i = 0; i < dense.size(); ++i) {
    if (i > 0 && !(dense[i].time > dense[i - 1].time))
      throw DataError("frame times do not increase at frame " + std::to_string(dense[i].index) +
                      " (" + std::to_string(dense[i].time) + " s)");
    anim.times.push_back(dense[i].time);
  }
  const std::size_t nc = keys.components.size();

  if (o.mode == MorphMode::PerFrame) {
    for (std::size_t i = 0; i < dense.size(); ++i) {
      if (i % 16 == 0) {
        progress.throwIfCancelled();
        progress.report(static_cast<double>(i) / static_cast<double>(dense.size()),
                        "deforming frames");
      }
      s.targets.push_back(
          target("frame " + std::to_string(dense[i].index), mesh.deform(dense[i].face)));
      std::vector<double> w(dense.size(), 0.0);
      w[i] = 1.0;
      anim.weights.push_back(std::move(w));
    }
  } else {
    // The targets: (component, class, mask) in component order, then class and mask order.
    using Key = std::tuple<std::size_t, std::string, int>;
    std::map<Key, std::size_t> index;
    for (std::size_t k = 0; k < nc; ++k) {
      const PersonaComponent* pc = persona.find(keys.components[k]);
      if (!pc) continue;
      for (const auto& cls : pc->classes)
        for (std::size_t m = 0; m < cls.masks.size(); ++m)
          index[{k, cls.label, static_cast<int>(m)}];
    }
    std::map<Key, bool> used;
    for (const auto& f : keys.frames)
      for (std::size_t k = 0; k < f.components.size(); ++k)
        if (f.components[k].matched())
          used[{k, f.components[k].matchedClass, f.components[k].maskIndex}] = true;
    std::size_t next = 0;
    for (auto it = index.begin(); it != index.end();) {
      if (!o.allMasks && !used.count(it->first)) {
        it = index.erase(it);
        continue;
      }
      it->second = next++;
      ++it;
    }
    // Ordered as the map (component, class label, mask): the scene's target order.
    std::vector<const Points3*> masks(nc, &persona.neutral.mask);
    std::size_t done = 0;
    for (const auto& entry : index) {
      const Key& key = entry.first;
      if (done++ % 16 == 0) {
        progress.throwIfCancelled();
        progress.report(static_cast<double>(done) / static_cast<double>(index.size()),
                        "deforming Persona masks");
      }
      const auto& [k, label, m] = key;
      const PersonaClass* cls = persona.find(keys.components[k])->find(label);
      if (!cls || static_cast<std::size_t>(m) >= cls->masks.size())
        throw DataError("the keyframes name mask " + std::to_string(m) + " of " +
                        keys.components[k] + " class '" + label + "', which the Persona lacks");
      const PersonaMask& pm = cls->masks[static_cast<std::size_t>(m)];
      masks[k] = &pm.vertices;
      const Points3 face = composeFace(keys.components, masks, persona.neutral.mask);
      masks[k] = &persona.neutral.mask;
      s.targets.push_back(target(keys.components[k] + ":" + label + ":" + std::to_string(m) +
                                     " (actor frame " + std::to_string(pm.source.frame) + ")",
                                 mesh.deform(face)));
      out.maskTargets.push_back({keys.components[k], label, m, pm.source});
    }
    const DenseWeights weights = denseWeights(keys, o.blendWindow);
    for (std::size_t i = 0; i < dense.size(); ++i) {
      std::vector<double> w(s.targets.size(), 0.0);
      for (std::size_t k = 0; k < nc; ++k)
        for (const KeyframeWeight& kw : weights[i][k]) {
          const DrivenComponent& c = keys.frames[kw.frame].components[k];
          w[index.at({k, c.matchedClass, c.maskIndex})] += kw.weight;
        }
      anim.weights.push_back(std::move(w));
    }
  }
  progress.report(1.0, "scene made");
  if (!s.targets.empty()) s.animations.push_back(std::move(anim));
  return out;
}

}  // namespace persona
