#include "persona/persona/build.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <map>
#include <set>

#include "persona/core/error.h"
#include "persona/geometry/hausdorff.h"
#include "persona/mask/mask_depth.h"
#include "persona/mask/mask_topology.h"
#include "persona/persona/neutral.h"
#include "persona/scan/bosphorus.h"
#include "persona_internal.h"

namespace persona {

NeutralChoice NeutralChoice::parse(const std::string& text) {
  NeutralChoice c;
  if (text == "first-second") return c;
  if (text == "auto") {
    c.kind = Kind::Auto;
    return c;
  }
  char* end = nullptr;
  const long v = std::strtol(text.c_str(), &end, 10);
  if (text.empty() || *end != '\0' || v < 0 || v > std::numeric_limits<int>::max())
    throw InvalidArgument("must be 'auto', 'first-second' or a frame index, not '" + text + "'", {},
                          -1, "neutral");
  c.kind = Kind::Frame;
  c.frame = static_cast<int>(v);
  return c;
}

std::string_view toString(DepthPolicy p) {
  return p == DepthPolicy::PerClassSubject ? "per-class-subject" : "nearest-scan";
}

DepthPolicy depthPolicyFromString(std::string_view s) {
  if (s == "per-class-subject") return DepthPolicy::PerClassSubject;
  if (s == "nearest-scan") return DepthPolicy::NearestScan;
  throw InvalidArgument(
      "must be 'per-class-subject' or 'nearest-scan', not '" + std::string(s) + "'", {}, -1,
      "depth");
}

std::string_view toString(ShapeSource s) {
  return s == ShapeSource::Standard ? "standard" : s == ShapeSource::Auto ? "auto" : "head-motion";
}

ShapeSource shapeSourceFromString(std::string_view s) {
  if (s == "standard") return ShapeSource::Standard;
  if (s == "auto") return ShapeSource::Auto;
  if (s == "head-motion") return ShapeSource::Motion;
  throw InvalidArgument("must be 'standard', 'auto' or 'head-motion', not '" + std::string(s) + "'",
                        {}, -1, "shape");
}

// ------------------------------------------------------------------------ masks
namespace {
bool lowerGroup(int ibugIndex, bool allowNose) {
  const ibug::Group g = ibug::groupOf(ibugIndex);
  return g == ibug::Group::Jaw || g == ibug::Group::OuterLips || g == ibug::Group::InnerLips ||
         (allowNose && g == ibug::Group::LowerNose);
}
}  // namespace

MaskBuilder::MaskBuilder(const Model& model, const FaceShape* shape)
    : model_(model), mapping_(classMappingFromString(model.provenance.classMapping)) {
  // The face's own mask by the rule that made K0 from the mean face, or K0.
  const Points3 neutral = shape && shape->recovered ? maskFromFace3D(shape->points)
                                                    : MaskTopology::standard().neutral();
  for (const Point3& v : neutral) neutralZ_.push_back(v.z());
  for (const MaskVertex& v : MaskTopology::standard().vertices()) {
    if (!v.derived()) {
      lower_.push_back(lowerGroup(v.ibug, false));
      continue;
    }
    bool all = true, some = false;
    for (const auto* terms : {&v.x, &v.y})
      for (const MaskTerm& t : *terms) {
        all = all && lowerGroup(t.ibug, true);
        some = some || lowerGroup(t.ibug, false);
      }
    lower_.push_back(all && some);
  }
}

Points3 MaskBuilder::fromDerived(const Points2& xy, const DepthSample* sample) const {
  const MaskTopology& k0 = MaskTopology::standard();
  if (sample && sample->dz.size() != xy.size())
    throw InvalidArgument("depth sample " + sample->scan + " has " +
                          std::to_string(sample->dz.size()) + " offsets, the control mask " +
                          std::to_string(xy.size()) + " vertices");
  if (xy.size() != neutralZ_.size())
    throw InvalidArgument("a control mask of " + std::to_string(xy.size()) + " vertices, " +
                          std::to_string(k0.vertexCount()) + " expected");
  Points3 out(xy.size());
  for (std::size_t v = 0; v < xy.size(); ++v)
    out[v] =
        Point3(xy[v].x(), xy[v].y(), neutralZ_[v] + (sample && lower_[v] ? sample->dz[v] : 0.0));
  return out;
}

Points3 MaskBuilder::upperFaceMask(const Points2& registered) const {
  return fromDerived(MaskTopology::standard().derive2D(registered), nullptr);
}

Points3 MaskBuilder::lowerFaceMask(const Points2& registered, const DepthSample& sample) const {
  return fromDerived(MaskTopology::standard().derive2D(registered), &sample);
}

std::vector<std::vector<int>> MaskBuilder::chooseDepthSamples(
    const std::vector<std::string>& mouthClass, const std::vector<Eigen::VectorXd>& mouthPca,
    DepthPolicy policy, int subjects) const {
  const Component& mouth = component(ComponentId::Mouth);
  std::map<std::string, std::vector<int>> byClass;
  for (std::size_t i = 0; i < model_.depthSamples.size(); ++i)
    byClass[componentLabel(mouth, model_.depthSamples[i].className, mapping_)].push_back(
        static_cast<int>(i));
  std::map<std::string, std::vector<std::size_t>> frames;
  for (std::size_t f = 0; f < mouthClass.size(); ++f)
    if (!mouthClass[f].empty()) frames[mouthClass[f]].push_back(f);
  std::vector<std::vector<int>> out(mouthClass.size());
  auto dist = [&](std::size_t f, int s) {
    return (mouthPca[f] - model_.depthSamples[s].mouthPca).squaredNorm();
  };
  auto nearest = [&](std::size_t f, const std::vector<int>& candidates, int subject) {
    int best = -1;
    double bd = 0;
    for (int s : candidates) {
      if (subject >= 0 && model_.depthSamples[s].subject != subject) continue;
      const double d = dist(f, s);
      if (best < 0 || d < bd) best = s, bd = d;
    }
    return best;
  };
  for (const auto& [label, fs] : frames) {
    const auto it = byClass.find(label);
    if (it == byClass.end())
      throw InvalidArgument("the model has no depth sample of mouth class " + label +
                            " (no training scan of it): cannot give its masks depth");
    if (policy == DepthPolicy::NearestScan) {
      for (std::size_t f : fs) out[f] = {nearest(f, it->second, -1)};
      continue;
    }
    // Per subject, the sum over the class's frames of the distance to its nearest scan.
    std::map<int, double> cost, nearestOfFrame;
    for (std::size_t f : fs) {
      nearestOfFrame.clear();
      for (int s : it->second) {
        const double d = dist(f, s);
        const auto [e, fresh] = nearestOfFrame.emplace(model_.depthSamples[s].subject, d);
        if (!fresh) e->second = std::min(e->second, d);
      }
      for (const auto& [subj, d] : nearestOfFrame) cost[subj] += std::sqrt(d);
    }
    std::vector<std::pair<double, int>> ranked;  // (cost, subject): ties by subject number
    for (const auto& [subj, c] : cost) ranked.emplace_back(c, subj);
    std::sort(ranked.begin(), ranked.end());
    ranked.resize(std::min(ranked.size(), static_cast<std::size_t>(std::max(subjects, 1))));
    for (std::size_t f : fs)
      for (const auto& [c, subj] : ranked) out[f].push_back(nearest(f, it->second, subj));
  }
  return out;
}

std::optional<DepthSample> MaskBuilder::meanDepthSample(const std::vector<int>& samples) const {
  if (samples.empty()) return std::nullopt;
  DepthSample m = model_.depthSamples.at(static_cast<std::size_t>(samples.front()));
  for (std::size_t i = 1; i < samples.size(); ++i) {
    const DepthSample& s = model_.depthSamples.at(static_cast<std::size_t>(samples[i]));
    if (s.dz.size() != m.dz.size())
      throw InvalidArgument("depth sample " + s.scan + " has " + std::to_string(s.dz.size()) +
                            " offsets, " + m.scan + " " + std::to_string(m.dz.size()));
    for (std::size_t v = 0; v < m.dz.size(); ++v) m.dz[v] += s.dz[v];
    m.scan += "+" + s.scan;
  }
  for (double& z : m.dz) z /= static_cast<double>(samples.size());
  return m;
}

std::vector<int> componentVertices(const Component& c) {
  std::vector<int> v = c.points;
  v.push_back(c.anchor);
  std::sort(v.begin(), v.end());
  v.erase(std::unique(v.begin(), v.end()), v.end());
  return v;
}

double referenceDistance(const Component& c, const Points2& n) {
  switch (c.id) {
    case ComponentId::Mouth:
      return (n[ibug::kMouthRight] - n[ibug::kMouthLeft]).norm();
    case ComponentId::RightEye:
    case ComponentId::RightBrow:
      return (n[ibug::kRightEyeOuter] - n[ibug::kRightEyeInner]).norm();
    case ComponentId::LeftEye:
    case ComponentId::LeftBrow:
      return (n[ibug::kLeftEyeInner] - n[ibug::kLeftEyeOuter]).norm();
  }
  return 0.0;
}

// ------------------------------------------------------------------------ pruning
std::vector<PruneRemoval> pruneComponent(PersonaComponent& c, double l3, bool dryRun, bool merge) {
  const Component* table = findComponent(c.component);
  if (!table) throw InvalidArgument("unknown component '" + c.component + "'");
  const std::vector<int> vs = componentVertices(*table);
  auto shape = [&](const PersonaMask& m) {
    Points3 s;
    for (int v : vs) s.push_back(m.vertices.at(static_cast<std::size_t>(v)));
    return s;
  };
  std::vector<PruneRemoval> out;
  for (PersonaClass& k : c.classes) {
    std::vector<Points3> kept;
    std::vector<std::size_t> keptIndex;
    std::vector<PersonaMask> keep;
    std::vector<int> members;  // per kept mask: itself and the masks merged into it
    for (std::size_t i = 0; i < k.masks.size(); ++i) {
      const Points3 s = shape(k.masks[i]);
      bool removed = false;
      for (std::size_t j = 0; j < kept.size(); ++j) {
        const double d = modifiedHausdorff(s, kept[j]);
        if (d < l3) {
          out.push_back({c.component, k.label, static_cast<int>(i), k.masks[i].source,
                         k.masks[keptIndex[j]].source, d, l3});
          if (merge) {
            Points3& sum = keep[j].vertices;
            for (std::size_t v = 0; v < sum.size(); ++v) sum[v] += k.masks[i].vertices[v];
            ++members[j];
          }
          removed = true;
          break;
        }
      }
      if (removed) continue;
      kept.push_back(s);
      keptIndex.push_back(i);
      keep.push_back(k.masks[i]);
      members.push_back(1);
    }
    for (std::size_t j = 0; j < keep.size(); ++j)
      if (members[j] > 1)
        for (Point3& v : keep[j].vertices) v /= static_cast<double>(members[j]);
    if (!dryRun) {
      k.pruned += static_cast<int>(k.masks.size() - keep.size());
      k.masks = std::move(keep);
    }
  }
  return out;
}

std::vector<PruneRemoval> prunePersona(Persona& p, double fraction, bool dryRun, bool merge) {
  if (!(fraction > 0.0) || !std::isfinite(fraction))
    throw InvalidArgument("must be a positive fraction of the reference distance, e.g. 0.05", {},
                          -1, "l3");
  std::vector<PruneRemoval> out;
  for (PersonaComponent& c : p.components) {
    auto r = pruneComponent(c, fraction * c.referenceDistance, dryRun, merge);
    out.insert(out.end(), r.begin(), r.end());
  }
  if (!dryRun) {
    p.prune.applied = true;
    p.prune.l3Fraction = fraction;
    p.prune.removed += static_cast<int>(out.size());
    p.prune.merge = p.prune.merge || merge;
  }
  return out;
}

// ------------------------------------------------------------------------ build
void BuildOptions::check() const {
  // Named "l3", the method's name (and the flag's) for the fraction.
  if (prune && !(l3Fraction > 0.0)) throw InvalidArgument("must be positive", {}, -1, "l3");
  PERSONA_CHECK_OPTION(neutralMaxSpread, neutralMaxSpread > 0.0, "must be positive");
  PERSONA_CHECK_OPTION(smoothWindow, smoothWindow >= 1 && smoothWindow % 2 == 1,
                       "must be an odd number of frames (1: no smoothing)");
  PERSONA_CHECK_OPTION(depthSubjects, depthSubjects >= 1, "must be at least 1");
}

BuildResult buildPersona(const FrameClassifier& classifier, const Track& track,
                         const BuildOptions& o, const Progress& progress) {
  o.check();
  const Model& model = classifier.model();
  const FaceTrack& face = detail::selectFace(track, o.face, o.trackPath);
  BuildResult out;
  Persona& p = out.persona;
  p.modelIdentity = modelIdentity(model);
  p.modelPath = o.modelPath;
  p.trackPath = o.trackPath;
  p.trackVideo = track.video.path;
  p.face = face.id;
  p.depthPolicy = std::string(toString(o.depth));
  p.depthSubjects = o.depth == DepthPolicy::PerClassSubject ? o.depthSubjects : 1;
  const detail::FaceAnalysis analysed =
      detail::analyseFace(classifier, face, track.video,
                          {o.registration, o.shape, o.neutral, o.neutralMaxSpread, o.depth,
                           o.smoothWindow, o.depthSubjects, o.modelPath, "the actor"},
                          progress);
  const NeutralEstimate& ne = analysed.neutral;
  const detail::Analysis& a = analysed.analysis;
  if (!ne.warning.empty()) out.warnings.push_back(ne.warning);
  p.registration = std::string(toString(o.registration));
  p.shape = analysed.shape;
  p.neutral = ne.info;
  p.neutral.mask = analysed.masks->upperFaceMask(ne.info.points);
  p.framesTotal = static_cast<int>(face.frames.size());
  p.framesTracked = face.successCount();
  const auto& table = model.components;
  std::vector<std::map<std::string, PersonaClass>> classes(table.size());
  for (std::size_t f = 0; f < a.frames.size(); ++f) {
    const detail::FrameAnalysis& fa = a.frames[f];
    if (!fa.tracked) continue;
    bool used = false;
    for (std::size_t k = 0; k < table.size(); ++k) {
      const detail::ComponentScores& r = fa.results[k];
      if (r.interpretation.kind == Interpretation::Kind::Unknown) {
        ++out.unknownFrames;
        continue;
      }
      used = true;
      PersonaClass& pc = classes[k][r.interpretation.label];
      pc.label = r.interpretation.label;
      ++pc.framesClassified;
      PersonaMask m;
      m.source = {track.video.path, face.id, fa.index, fa.time};
      m.score = r.scores[static_cast<std::size_t>(r.interpretation.first)];
      m.vertices = a.mask(f, k, &m.depthScan);
      pc.masks.push_back(std::move(m));
    }
    p.framesUsed += used;
  }
  for (std::size_t k = 0; k < table.size(); ++k) {
    PersonaComponent c;
    c.component = table[k].component;
    c.referenceDistance = referenceDistance(*findComponent(c.component), p.neutral.points);
    for (auto& [label, pc] : classes[k]) {
      std::set<std::string> subjects;  // per mask its depth subjects ("bs004+bs007")
      for (const auto& m : pc.masks) {
        std::string who;
        for (std::size_t at = 0; at < m.depthScan.size();) {
          const std::size_t end = std::min(m.depthScan.find('+', at), m.depthScan.size());
          const std::string stem = m.depthScan.substr(at, end - at);
          who += (who.empty() ? "" : "+") + stem.substr(0, stem.find('_'));
          at = end + 1;
        }
        if (!who.empty()) subjects.insert(who);
      }
      pc.depthSubject = subjects.size() == 1 ? *subjects.begin() : subjects.empty() ? "" : "mixed";
      c.classes.push_back(std::move(pc));
    }
    if (c.classes.empty())
      out.warnings.push_back(c.component + ": no frame was classified; the component has no class");
    p.components.push_back(std::move(c));
  }
  p.prune.l3Fraction = o.l3Fraction;
  if (o.prune) out.removed = prunePersona(p, o.l3Fraction, false, o.mergePruned);
  return out;
}

}  // namespace persona
