#include "persona/persona/drive.h"

#include <algorithm>
#include <map>
#include <nlohmann/json.hpp>

#include "core/json_fields.h"
#include "persona/core/error.h"
#include "persona/core/files.h"
#include "persona/core/text.h"
#include "persona/geometry/hausdorff.h"
#include "persona/mask/mask_topology.h"
#include "persona_internal.h"

namespace persona {

using nlohmann::json;

void DriveOptions::check() const {
  if (!(neutralMaxSpread > 0.0)) throw InvalidArgument("--neutral-spread must be positive");
}

std::string_view toString(DriveOptions::Match m) {
  return m == DriveOptions::Match::Retargeted ? "retargeted" : "direct";
}

DriveOptions::Match matchFromString(std::string_view s) {
  if (s == "retargeted") return DriveOptions::Match::Retargeted;
  if (s == "direct") return DriveOptions::Match::Direct;
  throw InvalidArgument("--match must be 'retargeted' or 'direct', not '" + std::string(s) + "'");
}

bool DrivenFrame::keyframe() const {
  return std::any_of(components.begin(), components.end(),
                     [](const DrivenComponent& c) { return c.matched(); });
}

int DriveResult::keyframeCount() const {
  return static_cast<int>(std::count_if(frames.begin(), frames.end(),
                                        [](const DrivenFrame& f) { return f.keyframe(); }));
}

namespace {
// A component's vertices, x, y, minus the anchor's.
Points2 anchored(const std::vector<int>& vs, int anchor, const Points3& m) {
  Points2 out;
  out.reserve(vs.size());
  const Point2 a = m[static_cast<std::size_t>(anchor)].head<2>();
  for (int v : vs) out.push_back(m[static_cast<std::size_t>(v)].head<2>() - a);
  return out;
}
}  // namespace

DriveResult drive(const FrameClassifier& classifier, const Persona& persona, const Track& userTrack,
                  const DriveOptions& o, const Progress& progress) {
  o.check();
  const Model& model = classifier.model();
  DriveResult r;
  r.modelIdentity = modelIdentity(model);
  checkSameModel(persona, r.modelIdentity,
                 o.personaPath.empty() ? std::string("the Persona") : o.personaPath);
  const FaceTrack& face = detail::selectFace(userTrack, o.face, o.trackPath);
  r.personaPath = o.personaPath;
  r.personaIdentity = personaIdentity(persona);
  r.trackPath = o.trackPath;
  r.video = userTrack.video.path;
  r.face = face.id;
  r.match = o.match;
  const NeutralEstimate ne = estimateNeutral(face, model.reference, o.neutral, o.neutralMaxSpread);
  if (!ne.warning.empty()) r.warnings.push_back(ne.warning);
  r.neutral = ne.info;
  const MaskBuilder masks(model);
  r.neutral.mask = masks.upperFaceMask(ne.info.points);
  const detail::Analysis a = detail::analyse(classifier, face, ne.info.points, masks, o.depth,
                                             "the model", progress.sub(0.0, 0.5));

  // Per component: its vertices, anchor, and the Persona's masks as anchored shapes.
  struct Comp {
    const Component* table = nullptr;
    const PersonaComponent* persona = nullptr;
    std::vector<int> vertices;
    std::vector<std::vector<Points2>> shapes;  // per Persona class, per mask
    Points2 actorNeutral, userNeutral;         // anchored
  };
  std::vector<Comp> comps(model.components.size());
  Points3 userNeutralMask(ibug::kCount), actorNeutralMask(ibug::kCount);
  for (int i = 0; i < ibug::kCount; ++i) {
    userNeutralMask[i] = Point3(ne.info.points[i].x(), ne.info.points[i].y(), 0);
    actorNeutralMask[i] = Point3(persona.neutral.points[i].x(), persona.neutral.points[i].y(), 0);
  }
  for (std::size_t k = 0; k < comps.size(); ++k) {
    Comp& c = comps[k];
    r.components.push_back(model.components[k].component);
    c.table = findComponent(model.components[k].component);
    c.persona = persona.find(model.components[k].component);
    c.vertices = componentVertices(*c.table);
    c.actorNeutral = anchored(c.vertices, c.table->anchor, actorNeutralMask);
    c.userNeutral = anchored(c.vertices, c.table->anchor, userNeutralMask);
    if (c.persona)
      for (const auto& pc : c.persona->classes) {
        c.shapes.emplace_back();
        for (const auto& m : pc.masks)
          c.shapes.back().push_back(anchored(c.vertices, c.table->anchor, m.vertices));
      }
  }

  const Progress sub = progress.sub(0.5, 1.0);
  Points3 user68(ibug::kCount);
  for (std::size_t f = 0; f < a.frames.size(); ++f) {
    if (f % 256 == 0) {
      sub.throwIfCancelled();
      sub.report(static_cast<double>(f) / static_cast<double>(a.frames.size()), "choosing masks");
    }
    const detail::FrameAnalysis& fa = a.frames[f];
    DrivenFrame df;
    df.index = fa.index;
    df.time = fa.time;
    df.tracked = fa.tracked;
    if (fa.tracked) {
      for (int i = 0; i < ibug::kCount; ++i)
        user68[i] = Point3(fa.registered[i].x(), fa.registered[i].y(), 0);
      for (std::size_t k = 0; k < comps.size(); ++k) {
        const Comp& c = comps[k];
        const detail::ComponentScores& cs = fa.results[k];
        const auto& classes = model.components[k].classes;
        DrivenComponent dc;
        dc.component = model.components[k].component;
        dc.kind = cs.interpretation.kind;
        dc.label = cs.interpretation.label;
        if (dc.kind != Interpretation::Kind::Unknown) {
          dc.score = cs.scores[static_cast<std::size_t>(cs.interpretation.first)];
          dc.userMask = a.mask(f, k);
          const PersonaClass* pc = c.persona ? c.persona->find(dc.label) : nullptr;
          if (!pc && dc.kind == Interpretation::Kind::Composite && c.persona) {
            pc = c.persona->find(classes[static_cast<std::size_t>(cs.interpretation.first)]);
            dc.fallback = pc != nullptr;
          }
          if (pc) {
            Points2 user = anchored(c.vertices, c.table->anchor, user68);
            if (o.match == DriveOptions::Match::Retargeted)
              for (std::size_t i = 0; i < user.size(); ++i)
                user[i] += c.actorNeutral[i] - c.userNeutral[i];
            const auto& shapes = c.shapes[static_cast<std::size_t>(pc - c.persona->classes.data())];
            for (std::size_t m = 0; m < shapes.size(); ++m) {
              const double d = modifiedHausdorff(user, shapes[m]);
              if (dc.maskIndex < 0 || d < dc.distance) {
                dc.maskIndex = static_cast<int>(m);
                dc.distance = d;
              }
            }
            dc.matchedClass = pc->label;
            dc.mask = pc->masks[static_cast<std::size_t>(dc.maskIndex)].vertices;
            dc.source = pc->masks[static_cast<std::size_t>(dc.maskIndex)].source;
          }
        }
        df.components.push_back(std::move(dc));
      }
    }
    r.frames.push_back(std::move(df));
  }
  sub.report(1.0, "masks chosen");
  return r;
}

// ------------------------------------------------------------------------ dense output
std::vector<DenseFrame> densify(const DriveResult& r, const Persona& persona, int blendWindow) {
  const std::size_t n = r.frames.size(), nc = r.components.size();
  std::vector<DenseFrame> out(n);
  for (std::size_t i = 0; i < n; ++i) {
    out[i].index = r.frames[i].index;
    out[i].time = r.frames[i].time;
    out[i].components.resize(nc);
  }
  for (std::size_t k = 0; k < nc; ++k) {
    std::vector<std::size_t> keys;
    for (std::size_t i = 0; i < n; ++i)
      if (r.frames[i].tracked && r.frames[i].components[k].matched()) keys.push_back(i);
    std::size_t next = 0;
    for (std::size_t i = 0; i < n; ++i) {
      DenseComponent& d = out[i].components[k];
      if (keys.empty()) {
        d.mask = persona.neutral.mask;
        continue;
      }
      while (next < keys.size() && keys[next] < i) ++next;
      if (next < keys.size() && keys[next] == i) {
        d.mask = r.frames[i].components[k].mask;
        d.keyframe = true;
      } else if (next == 0) {
        d.mask = r.frames[keys.front()].components[k].mask;
      } else if (next == keys.size()) {
        d.mask = r.frames[keys.back()].components[k].mask;
      } else {
        const std::size_t a = keys[next - 1], b = keys[next];
        const double t = static_cast<double>(r.frames[i].index - r.frames[a].index) /
                         static_cast<double>(r.frames[b].index - r.frames[a].index);
        const Points3& ma = r.frames[a].components[k].mask;
        const Points3& mb = r.frames[b].components[k].mask;
        d.mask.resize(ma.size());
        for (std::size_t v = 0; v < ma.size(); ++v) d.mask[v] = (1.0 - t) * ma[v] + t * mb[v];
      }
    }
    if (blendWindow > 1) {
      const std::ptrdiff_t h = blendWindow / 2;
      std::vector<Points3> blended(n);
      for (std::size_t i = 0; i < n; ++i) {
        const std::ptrdiff_t lo = std::max<std::ptrdiff_t>(0, static_cast<std::ptrdiff_t>(i) - h);
        const std::ptrdiff_t hi = std::min<std::ptrdiff_t>(static_cast<std::ptrdiff_t>(n) - 1,
                                                           static_cast<std::ptrdiff_t>(i) + h);
        Points3 m(out[i].components[k].mask.size(), Point3::Zero());
        for (std::ptrdiff_t j = lo; j <= hi; ++j)
          for (std::size_t v = 0; v < m.size(); ++v)
            m[v] += out[static_cast<std::size_t>(j)].components[k].mask[v];
        for (auto& p : m) p /= static_cast<double>(hi - lo + 1);
        blended[i] = std::move(m);
      }
      for (std::size_t i = 0; i < n; ++i) out[i].components[k].mask = std::move(blended[i]);
    }
  }
  // The whole face: each iBUG point from the component that owns it.
  const MaskTopology& k0 = MaskTopology::standard();
  std::vector<int> owner(ibug::kCount, -1);
  std::size_t mouth = nc;
  for (std::size_t k = 0; k < nc; ++k)
    if (r.components[k] == "mouth") mouth = k;
  for (std::size_t k = 0; k < nc; ++k) {
    if (k == mouth) continue;
    for (int v : componentVertices(*findComponent(r.components[k])))
      if (owner[v] < 0) owner[v] = static_cast<int>(k);
  }
  for (std::size_t i = 0; i < n; ++i) {
    const Points3& base = mouth < nc ? out[i].components[mouth].mask : persona.neutral.mask;
    Points2 xy68(ibug::kCount);
    for (int v = 0; v < ibug::kCount; ++v) {
      const Points3& src =
          owner[v] >= 0 ? out[i].components[static_cast<std::size_t>(owner[v])].mask : base;
      xy68[v] = src[static_cast<std::size_t>(v)].head<2>();
    }
    const Points2 xy = k0.derive2D(xy68);
    out[i].face.resize(xy.size());
    for (std::size_t v = 0; v < xy.size(); ++v)
      out[i].face[v] = Point3(xy[v].x(), xy[v].y(), base[v].z());
  }
  return out;
}

// ------------------------------------------------------------------------ files
namespace {
constexpr const char* kFormat = "persona-keyframes";
constexpr int kVersion = 1;

}  // namespace

std::string serializeKeyframes(const DriveResult& r) {
  int tracked = 0;
  json keys = json::array();
  for (const auto& f : r.frames) {
    tracked += f.tracked;
    if (!f.keyframe()) continue;
    json comps = json::array();
    for (const auto& c : f.components) {
      if (!c.matched()) continue;
      comps.push_back({{"component", c.component},
                       {"class", c.label},
                       {"kind", toString(c.kind)},
                       {"score", c.score},
                       {"matched_class", c.matchedClass},
                       {"fallback", c.fallback},
                       {"distance", c.distance},
                       {"mask_index", c.maskIndex},
                       {"source",
                        {{"video", c.source.video},
                         {"face", c.source.face},
                         {"frame", c.source.frame},
                         {"time", c.source.time}}},
                       {"mask", detail::pointsJson(c.mask)},
                       {"user_mask", detail::pointsJson(c.userMask)}});
    }
    keys.push_back({{"frame", f.index}, {"time", f.time}, {"components", comps}});
  }
  json j;
  j["format"] = kFormat;
  j["version"] = kVersion;
  j["model"] = {{"identity", r.modelIdentity}};
  j["persona"] = {{"path", r.personaPath}, {"identity", r.personaIdentity}};
  j["user"] = {{"track", r.trackPath},
               {"video", r.video},
               {"face", r.face},
               {"frames", r.frames.size()},
               {"tracked", tracked}};
  j["match"] = toString(r.match);
  j["components"] = r.components;
  j["neutral"] = {{"rule", r.neutral.rule}, {"frames", r.neutral.frames}};
  j["warnings"] = r.warnings;
  j["keyframe_count"] = keys.size();
  j["keyframes"] = keys;
  return j.dump(1) + "\n";
}

void writeKeyframes(const std::filesystem::path& path, const DriveResult& r) {
  writeFileAtomic(path, serializeKeyframes(r));
}

KeyframesSummary readKeyframesSummary(const std::filesystem::path& path) {
  const std::string file = path.string();
  const json j = detail::parseJson(readTextFile(path), file,
                                   "not a keyframes file (corrupt or truncated JSON)");
  const detail::JsonFields r{file};
  KeyframesSummary s;
  s.version = r.formatVersion(j, kFormat, kVersion, "keyframes");
  s.modelIdentity = r.string(r.at(r.at(j, "model", ""), "identity", "model."), "model.identity");
  s.frames = r.integer(r.at(r.at(j, "user", ""), "frames", "user."), "user.frames");
  s.trackPath = r.string(r.at(r.at(j, "user", ""), "track", "user."), "user.track");
  const json& k = r.at(j, "keyframes", "");
  if (!k.is_array()) r.fail("keyframes", "not a list");
  s.keyframes = static_cast<int>(k.size());
  return s;
}

DriveResult readKeyframes(const std::filesystem::path& path, const Track& userTrack) {
  const std::string file = path.string();
  return detail::guardJson(file, [&] {
    const json j = detail::parseJson(readTextFile(path), file,
                                     "not a keyframes file (corrupt or truncated JSON)");
    const detail::JsonFields r{file};
    r.formatVersion(j, kFormat, kVersion, "keyframes");
    DriveResult d;
    d.modelIdentity = r.string(r.at(r.at(j, "model", ""), "identity", "model."), "model.identity");
    const json& p = r.at(j, "persona", "");
    d.personaPath = r.string(r.at(p, "path", "persona."), "persona.path");
    if (p.contains("identity")) d.personaIdentity = r.string(p["identity"], "persona.identity");
    const json& u = r.at(j, "user", "");
    d.trackPath = r.string(r.at(u, "track", "user."), "user.track");
    d.video = r.string(r.at(u, "video", "user."), "user.video");
    d.face = r.integer(r.at(u, "face", "user."), "user.face");
    const int frames = r.integer(r.at(u, "frames", "user."), "user.frames", 0);
    d.match = matchFromString(r.string(r.at(j, "match", ""), "match"));
    const json& comps = r.at(j, "components", "");
    if (!comps.is_array()) r.fail("components", "not a list");
    for (std::size_t k = 0; k < comps.size(); ++k) {
      d.components.push_back(r.string(comps[k], "components[" + std::to_string(k) + "]"));
      if (!findComponent(d.components.back()))
        r.fail("components[" + std::to_string(k) + "]", "not a facial component");
    }
    const json& nj = r.at(j, "neutral", "");
    d.neutral.rule = r.string(r.at(nj, "rule", "neutral."), "neutral.rule");
    const FaceTrack* face = nullptr;
    for (const auto& f : userTrack.faces)
      if (f.id == d.face) face = &f;
    if (!face)
      throw FormatError("the user's track has no face " + std::to_string(d.face) +
                            " (the keyframes were driven from another track?)",
                        file, -1, "user.face");
    if (static_cast<int>(face->frames.size()) != frames)
      throw FormatError("the keyframes cover " + std::to_string(frames) +
                            " frames, the user's track has " + std::to_string(face->frames.size()) +
                            " (the keyframes were driven from another track?)",
                        file, -1, "user.frames");
    std::map<int, std::size_t> at;
    for (const auto& tf : face->frames) {
      DrivenFrame f;
      f.index = tf.index;
      f.time = tf.time;
      f.tracked = tf.success;
      f.components.resize(d.components.size());
      for (std::size_t k = 0; k < d.components.size(); ++k)
        f.components[k].component = d.components[k];
      at[f.index] = d.frames.size();
      d.frames.push_back(std::move(f));
    }
    const int nv = MaskTopology::standard().vertexCount();
    const json& keys = r.at(j, "keyframes", "");
    if (!keys.is_array()) r.fail("keyframes", "not a list");
    for (std::size_t i = 0; i < keys.size(); ++i) {
      const std::string kf = "keyframes[" + std::to_string(i) + "]";
      const int index = r.integer(r.at(keys[i], "frame", kf + "."), kf + ".frame", 0);
      const auto it = at.find(index);
      if (it == at.end() || !d.frames[it->second].tracked)
        r.fail(kf + ".frame",
               "frame " + std::to_string(index) + " is not a tracked frame of the user's track");
      DrivenFrame& f = d.frames[it->second];
      const json& cs = r.at(keys[i], "components", kf + ".");
      if (!cs.is_array()) r.fail(kf + ".components", "not a list");
      for (std::size_t c = 0; c < cs.size(); ++c) {
        const std::string cf = kf + ".components[" + std::to_string(c) + "]";
        const std::string name = r.string(r.at(cs[c], "component", cf + "."), cf + ".component");
        const auto pos = std::find(d.components.begin(), d.components.end(), name);
        if (pos == d.components.end()) r.fail(cf + ".component", "not one of \"components\"");
        DrivenComponent& dc = f.components[static_cast<std::size_t>(pos - d.components.begin())];
        dc.label = r.string(r.at(cs[c], "class", cf + "."), cf + ".class");
        const std::string kind = r.string(r.at(cs[c], "kind", cf + "."), cf + ".kind");
        dc.kind = kind == "composite" ? Interpretation::Kind::Composite
                                      : (kind == "simple" ? Interpretation::Kind::Simple
                                                          : Interpretation::Kind::Unknown);
        dc.score = r.number(r.at(cs[c], "score", cf + "."), cf + ".score");
        dc.matchedClass = r.string(r.at(cs[c], "matched_class", cf + "."), cf + ".matched_class");
        dc.maskIndex = r.integer(r.at(cs[c], "mask_index", cf + "."), cf + ".mask_index", 0);
        dc.distance = r.number(r.at(cs[c], "distance", cf + "."), cf + ".distance");
        const json& src = r.at(cs[c], "source", cf + ".");
        dc.source.video = r.string(r.at(src, "video", cf + ".source."), cf + ".source.video");
        dc.source.face = r.integer(r.at(src, "face", cf + ".source."), cf + ".source.face");
        dc.source.frame = r.integer(r.at(src, "frame", cf + ".source."), cf + ".source.frame", 0);
        dc.source.time = r.number(r.at(src, "time", cf + ".source."), cf + ".source.time");
        dc.mask = r.pointList<3, Points3>(r.at(cs[c], "mask", cf + "."), cf + ".mask",
                                          static_cast<std::size_t>(nv), "vertices");
        if (cs[c].contains("user_mask") && !cs[c]["user_mask"].empty())
          dc.userMask = r.pointList<3, Points3>(cs[c]["user_mask"], cf + ".user_mask",
                                                static_cast<std::size_t>(nv), "vertices");
      }
    }
    return d;
  });
}

void checkKeyframesPersona(const DriveResult& k, const Persona& p, const std::string& keyframesFile,
                           const std::string& personaFile) {
  const std::string id = personaIdentity(p);
  if (k.personaIdentity.empty())
    throw FormatError(
        "records no Persona identity (written before keyframes did): drive again "
        "to show it against " +
            personaFile,
        keyframesFile, -1, "persona.identity");
  if (k.personaIdentity != id)
    throw FormatError("driven from another Persona (" + k.personaIdentity + ", " +
                          (k.personaPath.empty() ? std::string("?") : k.personaPath) + "), not " +
                          personaFile + " (" + id + ")",
                      keyframesFile, -1, "persona.identity");
  checkSameModel(p, k.modelIdentity, keyframesFile);
}

std::string denseCsv(const DriveResult& r, const std::vector<DenseFrame>& dense) {
  std::string out = "frame,time";
  for (const auto& c : r.components) out += "," + c + "_class," + c + "_score," + c + "_match";
  const int nv = MaskTopology::standard().vertexCount();
  for (int v = 0; v < nv; ++v)
    for (const char* a : {"x", "y", "z"}) out += ",v" + std::to_string(v) + "_" + a;
  out += "\n";
  for (std::size_t i = 0; i < dense.size(); ++i) {
    const DrivenFrame& f = r.frames[i];
    out += std::to_string(f.index) + "," + text::formatDouble(f.time);
    for (std::size_t k = 0; k < r.components.size(); ++k) {
      if (!f.tracked || f.components[k].kind == Interpretation::Kind::Unknown) {
        out += ",,,";
        continue;
      }
      const DrivenComponent& c = f.components[k];
      out += "," + c.label + "," + text::formatDouble(c.score) + "," + c.matchedClass;
    }
    for (const auto& p : dense[i].face)
      out += "," + text::formatDouble(p.x()) + "," + text::formatDouble(p.y()) + "," +
             text::formatDouble(p.z());
    out += "\n";
  }
  return out;
}

}  // namespace persona
