#include "persona/persona/persona.h"

#include <algorithm>
#include <cstdio>
#include <nlohmann/json.hpp>

#include "core/json_fields.h"
#include "persona/core/error.h"
#include "persona/core/files.h"
#include "persona/core/text.h"
#include "persona/learn/components.h"
#include "persona/mask/mask_topology.h"
#include "persona_internal.h"

namespace persona {

using nlohmann::json;

namespace {
constexpr const char* kFormat = "persona-persona";

using Reader = detail::JsonFields;
}  // namespace

const PersonaClass* PersonaComponent::find(const std::string& label) const {
  const auto it =
      std::lower_bound(classes.begin(), classes.end(), label,
                       [](const PersonaClass& c, const std::string& l) { return c.label < l; });
  return it != classes.end() && it->label == label ? &*it : nullptr;
}

const PersonaComponent* Persona::find(const std::string& component) const {
  for (const auto& c : components)
    if (c.component == component) return &c;
  return nullptr;
}

int Persona::maskCount() const {
  int n = 0;
  for (const auto& c : components)
    for (const auto& k : c.classes) n += static_cast<int>(k.masks.size());
  return n;
}

std::string describeShape(const FaceShape& f) {
  if (!f.recovered) return f.note.empty() ? "K0's depth" : f.note;
  char b[400];
  std::snprintf(b, sizeof b,
                "own shape from head motion (%d still frames, head turning %.1f° RMS, "
                "reprojection %.2f px; on frames it was not fitted to %.2f px, %.2f px with "
                "K0's depth; depth %.2f mm from K0's on average)",
                f.frames, f.spreadDegrees, f.rms, f.heldOutRms, f.heldOutK0DepthRms, f.depthChange);
  return b;
}

std::string shapeSummaryJson(const FaceShape& f) {
  if (!f.recovered) return json{{"source", toString(ShapeSource::Standard)}}.dump();
  json j = detail::faceShapeJson(f);
  j.erase("points");
  return j.dump();
}

std::string serializePersona(const Persona& p) {
  json j;
  j["format"] = kFormat;
  j["version"] = Persona::kFormatVersion;
  j["model"] = {{"identity", p.modelIdentity}, {"path", p.modelPath}};
  j["actor"] = {{"track", p.trackPath},    {"video", p.trackVideo},      {"face", p.face},
                {"frames", p.framesTotal}, {"tracked", p.framesTracked}, {"used", p.framesUsed}};
  j["neutral"] = {{"rule", p.neutral.rule},
                  {"frames", p.neutral.frames},
                  {"points", detail::pointsJson(p.neutral.points)},
                  {"mask", detail::pointsJson(p.neutral.mask)}};
  if (p.registration != "2d") j["registration"] = p.registration;
  if (p.shape.recovered) j["shape"] = detail::faceShapeJson(p.shape);
  j["depth_policy"] = p.depthPolicy;
  // Written only when several, so a Persona of one depth subject keeps its bytes and identity.
  if (p.depthSubjects != 1) j["depth_subjects"] = p.depthSubjects;
  j["pruning"] = {{"applied", p.prune.applied},
                  {"l3_fraction", p.prune.l3Fraction},
                  {"removed", p.prune.removed},
                  {"merge", p.prune.merge}};
  json comps = json::array();
  for (const auto& c : p.components) {
    json classes = json::array();
    for (const auto& k : c.classes) {
      double sum = 0, lo = 0, hi = 0;
      int first = 0, last = 0;
      json masks = json::array();
      for (std::size_t i = 0; i < k.masks.size(); ++i) {
        const PersonaMask& m = k.masks[i];
        sum += m.score;
        lo = i ? std::min(lo, m.score) : m.score;
        hi = i ? std::max(hi, m.score) : m.score;
        first = i ? std::min(first, m.source.frame) : m.source.frame;
        last = i ? std::max(last, m.source.frame) : m.source.frame;
        masks.push_back({{"frame", m.source.frame},
                         {"time", m.source.time},
                         {"score", m.score},
                         {"depth_scan", m.depthScan},
                         {"vertices", detail::pointsJson(m.vertices)}});
      }
      const double n = static_cast<double>(k.masks.size());
      classes.push_back({{"label", k.label},
                         {"depth_subject", k.depthSubject},
                         {"statistics",
                          {{"frames", k.framesClassified},
                           {"masks", k.masks.size()},
                           {"pruned", k.pruned},
                           {"mean_score", n > 0 ? sum / n : 0.0},
                           {"min_score", lo},
                           {"max_score", hi},
                           {"first_frame", first},
                           {"last_frame", last}}},
                         {"masks", masks}});
      if (k.preferred >= 0) classes.back()["preferred"] = k.preferred;
    }
    comps.push_back({{"name", c.component},
                     {"reference_distance", c.referenceDistance},
                     {"l3", p.prune.l3Fraction * c.referenceDistance},
                     {"classes", classes}});
  }
  j["components"] = comps;
  return j.dump(1) + "\n";
}

Persona parsePersona(const std::string& text, const std::string& file) {
  json j;
  try {
    j = json::parse(text);
  } catch (const json::parse_error& e) {
    throw FormatError(
        std::string("not a Persona file (corrupt or truncated JSON: ") + e.what() + ")", file);
  }
  const Reader r{file};
  r.formatVersion(j, kFormat, Persona::kFormatVersion, "Persona");
  const std::size_t vertices = static_cast<std::size_t>(MaskTopology::standard().vertexCount());
  Persona p;
  const json& m = r.at(j, "model", "");
  p.modelIdentity = r.string(r.at(m, "identity", "model."), "model.identity");
  p.modelPath = r.string(r.at(m, "path", "model."), "model.path");
  const json& a = r.at(j, "actor", "");
  p.trackPath = r.string(r.at(a, "track", "actor."), "actor.track");
  p.trackVideo = r.string(r.at(a, "video", "actor."), "actor.video");
  p.face = r.integer(r.at(a, "face", "actor."), "actor.face");
  p.framesTotal = r.integer(r.at(a, "frames", "actor."), "actor.frames");
  p.framesTracked = r.integer(r.at(a, "tracked", "actor."), "actor.tracked");
  p.framesUsed = r.integer(r.at(a, "used", "actor."), "actor.used");
  const json& n = r.at(j, "neutral", "");
  detail::readNeutralRule(r, n, p.neutral);
  p.neutral.points =
      r.pointList<2, Points2>(r.at(n, "points", "neutral."), "neutral.points", ibug::kCount);
  p.neutral.mask =
      r.pointList<3, Points3>(r.at(n, "mask", "neutral."), "neutral.mask", vertices, "vertices");
  p.registration = detail::readRegistrationName(r, j);
  if (j.contains("shape")) p.shape = detail::readFaceShape(r, j["shape"], "shape");
  p.depthPolicy = r.string(r.at(j, "depth_policy", ""), "depth_policy");
  if (j.contains("depth_subjects"))  // optional: absent is one subject
    p.depthSubjects = r.wholeNumber(j["depth_subjects"], "depth_subjects", 1);
  const json& pr = r.at(j, "pruning", "");
  p.prune.applied = r.boolean(r.at(pr, "applied", "pruning."), "pruning.applied");
  p.prune.l3Fraction = r.number(r.at(pr, "l3_fraction", "pruning."), "pruning.l3_fraction");
  p.prune.removed = r.integer(r.at(pr, "removed", "pruning."), "pruning.removed");
  // Optional: files written before merging existed dropped their pruned masks.
  if (pr.is_object() && pr.contains("merge"))
    p.prune.merge = r.boolean(pr["merge"], "pruning.merge");
  const json& comps = r.at(j, "components", "");
  if (!comps.is_array()) r.fail("components", "not a list");
  for (std::size_t ci = 0; ci < comps.size(); ++ci) {
    const std::string f = "components[" + std::to_string(ci) + "].";
    PersonaComponent c;
    c.component = r.string(r.at(comps[ci], "name", f), f + "name");
    if (!findComponent(c.component)) r.fail(f + "name", "unknown component '" + c.component + "'");
    c.referenceDistance =
        r.number(r.at(comps[ci], "reference_distance", f), f + "reference_distance");
    const json& classes = r.at(comps[ci], "classes", f);
    if (!classes.is_array()) r.fail(f + "classes", "not a list");
    for (std::size_t ki = 0; ki < classes.size(); ++ki) {
      const std::string g = f + "classes[" + std::to_string(ki) + "].";
      const json& kj = classes[ki];
      PersonaClass k;
      k.label = r.string(r.at(kj, "label", g), g + "label");
      if (!c.classes.empty() && !(c.classes.back().label < k.label))
        r.fail(g + "label", "classes not sorted by label (or repeated): '" + k.label + "'");
      k.depthSubject = r.string(r.at(kj, "depth_subject", g), g + "depth_subject");
      const json& st = r.at(kj, "statistics", g);
      k.framesClassified =
          r.integer(r.at(st, "frames", g + "statistics."), g + "statistics.frames");
      k.pruned = r.integer(r.at(st, "pruned", g + "statistics."), g + "statistics.pruned");
      const json& masks = r.at(kj, "masks", g);
      if (!masks.is_array()) r.fail(g + "masks", "not a list");
      if (masks.empty())
        r.fail(g + "masks", "empty class '" + k.label + "' (a class holds at least one mask)");
      for (std::size_t mi = 0; mi < masks.size(); ++mi) {
        const std::string h = g + "masks[" + std::to_string(mi) + "].";
        PersonaMask pm;
        pm.source.video = p.trackVideo;
        pm.source.face = p.face;
        pm.source.frame = r.integer(r.at(masks[mi], "frame", h), h + "frame");
        pm.source.time = r.number(r.at(masks[mi], "time", h), h + "time");
        pm.score = r.number(r.at(masks[mi], "score", h), h + "score");
        pm.depthScan = r.string(r.at(masks[mi], "depth_scan", h), h + "depth_scan");
        pm.vertices = r.pointList<3, Points3>(r.at(masks[mi], "vertices", h), h + "vertices",
                                              vertices, "vertices");
        k.masks.push_back(std::move(pm));
      }
      // Optional (curation): the index of the class's preferred mask.
      if (kj.contains("preferred")) {
        k.preferred = r.wholeNumber(kj["preferred"], g + "preferred", 0);
        if (k.preferred >= static_cast<int>(k.masks.size()))
          r.fail(g + "preferred", "mask " + std::to_string(k.preferred) + " of class '" + k.label +
                                      "' does not exist (it has " + std::to_string(k.masks.size()) +
                                      " masks)");
      }
      c.classes.push_back(std::move(k));
    }
    p.components.push_back(std::move(c));
  }
  return p;
}

Persona readPersona(const std::filesystem::path& path) {
  return parsePersona(readTextFile(path), path.string());
}

void writePersona(const std::filesystem::path& path, const Persona& p) {
  writeFileAtomic(path, serializePersona(p));
}

std::string personaIdentity(const Persona& p) { return text::contentIdentity(serializePersona(p)); }

void checkSameModel(const Persona& p, const std::string& identity, const std::string& file) {
  if (p.modelIdentity != identity)
    throw Error(file + ": Persona was built with another model (its model " + p.modelIdentity +
                ", this model " + identity + "); build it again with this model");
}

}  // namespace persona
