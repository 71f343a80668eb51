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
#include "persona/persona/neutral.h"
#include "persona_internal.h"

namespace persona {

using nlohmann::json;

void DriveOptions::check() const {
  PERSONA_CHECK_OPTION(neutralMaxSpread, neutralMaxSpread > 0.0, "must be positive");
  PERSONA_CHECK_OPTION(smoothWindow, smoothWindow >= 1 && smoothWindow % 2 == 1,
                       "must be an odd number of frames (1: no smoothing)");
}

std::string_view toString(DriveOptions::Match m) {
  return m == DriveOptions::Match::Retargeted ? "retargeted" : "direct";
}

DriveOptions::Match matchFromString(std::string_view s) {
  if (s == "retargeted") return DriveOptions::Match::Retargeted;
  if (s == "direct") return DriveOptions::Match::Direct;
  throw InvalidArgument("must be 'retargeted' or 'direct', not '" + std::string(s) + "'", {}, -1,
                        "match");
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
  r.fps = userTrack.video.fps;
  r.face = face.id;
  r.match = o.match;
  r.smoothWindow = o.smoothWindow;
  // K_U takes depth as the Persona's masks did: as many depth subjects averaged.
  const detail::FaceAnalysis analysed =
      detail::analyseFace(classifier, face, userTrack.video,
                          {o.registration, o.shape, o.neutral, o.neutralMaxSpread, o.depth,
                           o.smoothWindow, persona.depthSubjects, "the model", "the user"},
                          progress.sub(0.0, 0.5));
  const NeutralEstimate& ne = analysed.neutral;
  const detail::Analysis& a = analysed.analysis;
  if (!ne.warning.empty()) r.warnings.push_back(ne.warning);
  r.registration = o.registration;
  r.userShape = analysed.shape;
  r.neutral = ne.info;
  r.neutral.mask = analysed.masks->upperFaceMask(ne.info.points);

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
            // The nearest mask; a curator's preferred mask wins a tie (README "Persona
            // curation"), otherwise the first in frame order does.
            for (std::size_t m = 0; m < shapes.size(); ++m) {
              const double d = modifiedHausdorff(user, shapes[m]);
              if (dc.maskIndex < 0 || d < dc.distance ||
                  (d == dc.distance && static_cast<int>(m) == pc->preferred)) {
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
DenseWeights denseWeights(const DriveResult& r, int blendWindow) {
  const std::size_t n = r.frames.size(), nc = r.components.size();
  DenseWeights out(n, std::vector<std::vector<KeyframeWeight>>(nc));
  for (std::size_t k = 0; k < nc; ++k) {
    std::vector<std::size_t> keys;
    for (std::size_t i = 0; i < n; ++i)
      if (r.frames[i].tracked && r.frames[i].components[k].matched()) keys.push_back(i);
    if (keys.empty()) continue;
    std::vector<std::vector<KeyframeWeight>> w(n);
    std::size_t next = 0;
    for (std::size_t i = 0; i < n; ++i) {
      while (next < keys.size() && keys[next] < i) ++next;
      if (next < keys.size() && keys[next] == i) {
        w[i] = {{i, 1.0}};
      } else if (next == 0) {
        w[i] = {{keys.front(), 1.0}};
      } else if (next == keys.size()) {
        w[i] = {{keys.back(), 1.0}};
      } else {
        const std::size_t a = keys[next - 1], b = keys[next];
        const double t = static_cast<double>(r.frames[i].index - r.frames[a].index) /
                         static_cast<double>(r.frames[b].index - r.frames[a].index);
        w[i] = {{a, 1.0 - t}, {b, t}};
      }
    }
    if (blendWindow > 1) {
      const std::ptrdiff_t h = blendWindow / 2;
      for (std::size_t i = 0; i < n; ++i) {
        const std::ptrdiff_t lo = std::max<std::ptrdiff_t>(0, static_cast<std::ptrdiff_t>(i) - h);
        const std::ptrdiff_t hi = std::min<std::ptrdiff_t>(static_cast<std::ptrdiff_t>(n) - 1,
                                                           static_cast<std::ptrdiff_t>(i) + h);
        const double share = 1.0 / static_cast<double>(hi - lo + 1);
        std::vector<KeyframeWeight>& mixed = out[i][k];
        for (std::ptrdiff_t j = lo; j <= hi; ++j)
          for (const KeyframeWeight& kw : w[static_cast<std::size_t>(j)]) {
            auto it = std::find_if(mixed.begin(), mixed.end(),
                                   [&](const KeyframeWeight& m) { return m.frame == kw.frame; });
            if (it == mixed.end()) it = mixed.insert(mixed.end(), KeyframeWeight{kw.frame, 0.0});
            it->weight += share * kw.weight;
          }
        std::sort(mixed.begin(), mixed.end(), [](const KeyframeWeight& x, const KeyframeWeight& y) {
          return x.frame < y.frame;
        });
      }
    } else {
      for (std::size_t i = 0; i < n; ++i) out[i][k] = std::move(w[i]);
    }
  }
  return out;
}

Points3 composeFace(const std::vector<std::string>& components,
                    const std::vector<const Points3*>& masks, const Points3& neutral) {
  const MaskTopology& k0 = MaskTopology::standard();
  const std::size_t nc = components.size();
  std::vector<int> owner(ibug::kCount, -1);
  std::size_t mouth = nc;
  for (std::size_t k = 0; k < nc; ++k)
    if (components[k] == "mouth") mouth = k;
  for (std::size_t k = 0; k < nc; ++k) {
    if (k == mouth) continue;
    for (int v : componentVertices(*findComponent(components[k])))
      if (owner[v] < 0) owner[v] = static_cast<int>(k);
  }
  const Points3& base = mouth < nc ? *masks[mouth] : neutral;
  Points2 xy68(ibug::kCount);
  for (int v = 0; v < ibug::kCount; ++v) {
    const Points3& src = owner[v] >= 0 ? *masks[static_cast<std::size_t>(owner[v])] : base;
    xy68[v] = src[static_cast<std::size_t>(v)].head<2>();
  }
  const Points2 xy = k0.derive2D(xy68);
  Points3 face(xy.size());
  for (std::size_t v = 0; v < xy.size(); ++v) face[v] = Point3(xy[v].x(), xy[v].y(), base[v].z());
  return face;
}

std::vector<DenseFrame> densify(const DriveResult& r, const Persona& persona, int blendWindow) {
  const std::size_t n = r.frames.size(), nc = r.components.size();
  const DenseWeights weights = denseWeights(r, blendWindow);
  std::vector<DenseFrame> out(n);
  std::vector<const Points3*> masks(nc);
  for (std::size_t i = 0; i < n; ++i) {
    out[i].index = r.frames[i].index;
    out[i].time = r.frames[i].time;
    out[i].components.resize(nc);
    for (std::size_t k = 0; k < nc; ++k) {
      DenseComponent& d = out[i].components[k];
      d.keyframe = r.frames[i].tracked && r.frames[i].components[k].matched();
      if (weights[i][k].empty()) {
        d.mask = persona.neutral.mask;
      } else {
        d.mask.assign(r.frames[weights[i][k].front().frame].components[k].mask.size(),
                      Point3::Zero());
        for (const KeyframeWeight& w : weights[i][k]) {
          const Points3& m = r.frames[w.frame].components[k].mask;
          for (std::size_t v = 0; v < d.mask.size(); ++v) d.mask[v] += w.weight * m[v];
        }
      }
      masks[k] = &d.mask;
    }
    out[i].face = composeFace(r.components, masks, persona.neutral.mask);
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
  j["user"] = {{"track", r.trackPath}, {"video", r.video},          {"fps", r.fps},
               {"face", r.face},       {"frames", r.frames.size()}, {"tracked", tracked}};
  if (r.corrections) j["user"]["corrections"] = json::parse(serializeCorrections(*r.corrections));
  if (r.userShape.recovered) j["user"]["shape"] = detail::faceShapeJson(r.userShape);
  j["match"] = toString(r.match);
  j["smooth"] = r.smoothWindow;
  if (r.registration != Registration::Image2D) j["registration"] = toString(r.registration);
  j["components"] = r.components;
  j["neutral"] = {{"rule", r.neutral.rule}, {"frames", r.neutral.frames}};
  j["warnings"] = r.warnings;
  // Every frame of the user's face, with its classes, so that readers can rebuild the dense
  // output and its CSV without the track.
  json frames = json::array();
  for (const auto& f : r.frames) {
    json o = {{"frame", f.index}, {"time", f.time}, {"tracked", f.tracked}};
    if (f.tracked) {
      json classes = json::array(), scores = json::array();
      for (const auto& c : f.components) {
        classes.push_back(c.label);
        scores.push_back(c.score);
      }
      o["classes"] = classes;
      o["scores"] = scores;
    }
    frames.push_back(std::move(o));
  }
  j["frames"] = frames;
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

namespace {
Interpretation::Kind kindFromLabel(const std::string& label) {
  if (label.empty()) return Interpretation::Kind::Unknown;
  return label.find('/') == std::string::npos ? Interpretation::Kind::Simple
                                              : Interpretation::Kind::Composite;
}

DriveResult parseKeyframesBody(const std::string& text, const std::string& file) {
  const json j = detail::parseJson(text, file, "not a keyframes file (corrupt or truncated JSON)");
  const detail::JsonFields r{file};
  r.formatVersion(j, kFormat, kVersion, "keyframes");
  const json& p = r.at(j, "persona", "");
  if (!j.contains("frames") || !p.is_object() || !p.contains("identity"))
    throw FormatError(
        "written before keyframes files recorded their frames and Persona; run persona drive "
        "again",
        file, -1, "frames");
  const std::size_t vertices = static_cast<std::size_t>(MaskTopology::standard().vertexCount());
  DriveResult d;
  d.modelIdentity = r.string(r.at(r.at(j, "model", ""), "identity", "model."), "model.identity");
  d.personaPath = r.string(r.at(p, "path", "persona."), "persona.path");
  d.personaIdentity = r.string(r.at(p, "identity", "persona."), "persona.identity");
  const json& u = r.at(j, "user", "");
  d.trackPath = r.string(r.at(u, "track", "user."), "user.track");
  d.video = r.string(r.at(u, "video", "user."), "user.video");
  d.fps = r.number(r.at(u, "fps", "user."), "user.fps");
  if (d.fps < 0) r.fail("user.fps", "must not be negative");
  d.face = r.integer(r.at(u, "face", "user."), "user.face", 0);
  // Written since drive takes corrections; absent when none were applied.
  if (u.contains("corrections"))
    d.corrections = parseCorrections(u.at("corrections").dump(), file + ": user.corrections");
  if (u.contains("shape")) d.userShape = detail::readFaceShape(r, u["shape"], "user.shape");
  const std::string match = r.string(r.at(j, "match", ""), "match");
  if (match != toString(DriveOptions::Match::Retargeted) &&
      match != toString(DriveOptions::Match::Direct))
    r.fail("match", "'" + match + "' is neither retargeted nor direct");
  d.match = matchFromString(match);
  // Written since drive smooths the user's points; older files were driven unsmoothed.
  if (j.contains("smooth")) {
    d.smoothWindow = r.integer(j["smooth"], "smooth", 1);
    if (d.smoothWindow % 2 == 0) r.fail("smooth", "must be an odd number of frames");
  }
  d.registration = registrationFromString(detail::readRegistrationName(r, j));
  const json& comps = r.at(j, "components", "");
  if (!comps.is_array()) r.fail("components", "not a list");
  for (std::size_t k = 0; k < comps.size(); ++k) {
    const std::string f = "components[" + std::to_string(k) + "]";
    d.components.push_back(r.string(comps[k], f));
    if (!findComponent(d.components.back()))
      r.fail(f, "unknown component '" + d.components.back() + "'");
  }
  const json& n = r.at(j, "neutral", "");
  detail::readNeutralRule(r, n, d.neutral);
  const json& w = r.at(j, "warnings", "");
  if (!w.is_array()) r.fail("warnings", "not a list");
  for (std::size_t i = 0; i < w.size(); ++i)
    d.warnings.push_back(r.string(w[i], "warnings[" + std::to_string(i) + "]"));

  const json& frames = r.at(j, "frames", "");
  if (!frames.is_array()) r.fail("frames", "not a list");
  const int count = r.integer(r.at(u, "frames", "user."), "user.frames", 0);
  if (static_cast<std::size_t>(count) != frames.size())
    r.fail("frames", "expected " + std::to_string(count) + " frames (user.frames), found " +
                         std::to_string(frames.size()));
  for (std::size_t i = 0; i < frames.size(); ++i) {
    const std::string f = "frames[" + std::to_string(i) + "].";
    DrivenFrame df;
    df.index = r.integer(r.at(frames[i], "frame", f), f + "frame", 0);
    df.time = r.number(r.at(frames[i], "time", f), f + "time");
    df.tracked = r.boolean(r.at(frames[i], "tracked", f), f + "tracked");
    if (i > 0 && df.index <= d.frames.back().index)
      r.fail(f + "frame", "frames are not in increasing order");
    if (df.tracked) {
      const json& classes = r.at(frames[i], "classes", f);
      const std::vector<double> scores = r.numbers(r.at(frames[i], "scores", f), f + "scores");
      if (!classes.is_array() || classes.size() != d.components.size() ||
          scores.size() != d.components.size())
        r.fail(f + "classes", "expected one class and score per component (" +
                                  std::to_string(d.components.size()) + ")");
      for (std::size_t k = 0; k < d.components.size(); ++k) {
        DrivenComponent c;
        c.component = d.components[k];
        c.label = r.string(classes[k], f + "classes[" + std::to_string(k) + "]");
        c.kind = kindFromLabel(c.label);
        c.score = scores[k];
        df.components.push_back(std::move(c));
      }
    }
    d.frames.push_back(std::move(df));
  }

  const json& keys = r.at(j, "keyframes", "");
  if (!keys.is_array()) r.fail("keyframes", "not a list");
  std::size_t at = 0;
  for (std::size_t i = 0; i < keys.size(); ++i) {
    const std::string f = "keyframes[" + std::to_string(i) + "].";
    const int index = r.integer(r.at(keys[i], "frame", f), f + "frame", 0);
    while (at < d.frames.size() && d.frames[at].index < index) ++at;
    if (at == d.frames.size() || d.frames[at].index != index || !d.frames[at].tracked)
      r.fail(f + "frame", "frame " + std::to_string(index) + " is not a tracked frame of frames");
    DrivenFrame& df = d.frames[at];
    const json& cs = r.at(keys[i], "components", f);
    if (!cs.is_array() || cs.empty()) r.fail(f + "components", "not a non-empty list");
    for (std::size_t ci = 0; ci < cs.size(); ++ci) {
      const std::string g = f + "components[" + std::to_string(ci) + "].";
      const std::string name = r.string(r.at(cs[ci], "component", g), g + "component");
      const auto it = std::find(d.components.begin(), d.components.end(), name);
      if (it == d.components.end()) r.fail(g + "component", "not in components: '" + name + "'");
      DrivenComponent& c = df.components[static_cast<std::size_t>(it - d.components.begin())];
      if (c.matched()) r.fail(g + "component", "'" + name + "' listed twice");
      if (r.string(r.at(cs[ci], "class", g), g + "class") != c.label)
        r.fail(g + "class", "differs from the frame's class '" + c.label + "'");
      const std::string kind = r.string(r.at(cs[ci], "kind", g), g + "kind");
      if (kind != toString(c.kind) || c.kind == Interpretation::Kind::Unknown)
        r.fail(g + "kind", "'" + kind + "' does not fit the class '" + c.label + "'");
      c.matchedClass = r.string(r.at(cs[ci], "matched_class", g), g + "matched_class");
      c.fallback = r.boolean(r.at(cs[ci], "fallback", g), g + "fallback");
      c.distance = r.number(r.at(cs[ci], "distance", g), g + "distance");
      c.maskIndex = r.integer(r.at(cs[ci], "mask_index", g), g + "mask_index", 0);
      const json& src = r.at(cs[ci], "source", g);
      c.source.video = r.string(r.at(src, "video", g + "source."), g + "source.video");
      c.source.face = r.integer(r.at(src, "face", g + "source."), g + "source.face", 0);
      c.source.frame = r.integer(r.at(src, "frame", g + "source."), g + "source.frame", 0);
      c.source.time = r.number(r.at(src, "time", g + "source."), g + "source.time");
      c.mask = r.pointList<3, Points3>(r.at(cs[ci], "mask", g), g + "mask", vertices, "vertices");
      if (cs[ci].contains("user_mask") && !cs[ci]["user_mask"].empty())
        c.userMask =
            r.pointList<3, Points3>(cs[ci]["user_mask"], g + "user_mask", vertices, "vertices");
    }
  }
  const int declared = r.integer(r.at(j, "keyframe_count", ""), "keyframe_count", 0);
  if (static_cast<std::size_t>(declared) != keys.size())
    r.fail("keyframe_count",
           "says " + std::to_string(declared) + ", the file lists " + std::to_string(keys.size()));
  return d;
}
}  // namespace

DriveResult parseKeyframes(const std::string& text, const std::string& file) {
  return detail::guardJson(file, [&] { return parseKeyframesBody(text, file); });
}

DriveResult readKeyframes(const std::filesystem::path& path) {
  return parseKeyframes(readTextFile(path), path.string());
}

void checkSamePersona(const DriveResult& k, const Persona& p, const std::string& keyframesFile,
                      const std::string& personaFile) {
  const std::string identity = personaIdentity(p);
  if (k.personaIdentity != identity)
    throw Error(keyframesFile + ": keyframes were driven from another Persona (theirs " +
                k.personaIdentity + ", " + personaFile + " is " + identity +
                "); run persona drive again with this Persona");
  for (const auto& f : k.frames)
    for (const auto& c : f.components) {
      if (!c.matched()) continue;
      const PersonaComponent* pc = p.find(c.component);
      const PersonaClass* cls = pc ? pc->find(c.matchedClass) : nullptr;
      if (!cls || static_cast<std::size_t>(c.maskIndex) >= cls->masks.size())
        throw FormatError("frame " + std::to_string(f.index) + " " + c.component + ": no mask " +
                              std::to_string(c.maskIndex) + " of class '" + c.matchedClass +
                              "' in " + personaFile,
                          keyframesFile, -1, "keyframes");
    }
}

void checkKeyframesTrack(const DriveResult& k, const Track& userTrack,
                         const std::string& keyframesFile) {
  const FaceTrack* face = nullptr;
  for (const auto& f : userTrack.faces)
    if (f.id == k.face) face = &f;
  if (!face)
    throw FormatError("the user's track has no face " + std::to_string(k.face) +
                          " (the keyframes were driven from another track?)",
                      keyframesFile, -1, "user.face");
  if (face->frames.size() != k.frames.size())
    throw FormatError("the keyframes cover " + std::to_string(k.frames.size()) +
                          " frames, the user's track has " + std::to_string(face->frames.size()) +
                          " (the keyframes were driven from another track?)",
                      keyframesFile, -1, "user.frames");
  for (std::size_t i = 0; i < k.frames.size(); ++i)
    if (k.frames[i].index != face->frames[i].index ||
        (k.frames[i].tracked && !face->frames[i].success))
      throw FormatError("frame " + std::to_string(k.frames[i].index) +
                            " is not a tracked frame of the user's track (the keyframes were "
                            "driven from another track?)",
                        keyframesFile, -1, "frames");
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
