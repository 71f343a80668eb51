#include <algorithm>

#include "persona/core/error.h"
#include "persona/learn/shape_from_motion.h"
#include "persona/mask/mask_topology.h"
#include "persona/persona/neutral.h"
#include "persona_internal.h"

namespace persona::detail {

const FaceTrack& selectFace(const Track& track, int id, const std::string& file) {
  const std::string where = file.empty() ? std::string("the track") : file;
  if (id >= 0) {
    for (const auto& f : track.faces)
      if (f.id == id) return f;
    std::string ids;
    for (const auto& f : track.faces) ids += (ids.empty() ? "" : ", ") + std::to_string(f.id);
    throw InvalidArgument(where + " has no face " + std::to_string(id) +
                          " (its faces: " + (ids.empty() ? std::string("none") : ids) + ")");
  }
  if (track.faces.size() == 1) return track.faces.front();
  if (track.faces.empty()) throw InvalidArgument(where + " holds no face");
  std::string list;
  for (const auto& f : track.faces)
    list += (list.empty() ? "" : ", ") + std::to_string(f.id) + " '" + f.label + "' (" +
            std::to_string(f.successCount()) + " frames)";
  throw InvalidArgument(where + " holds " + std::to_string(track.faces.size()) + " faces (" + list +
                        "): choose one of them");
}

Points3 Analysis::mask(std::size_t f, std::size_t k, std::string* depthScan) const {
  const Component* c = findComponent(model->components[k].component);
  const DepthSample* s = nullptr;
  if (c && c->region == FaceRegion::Lower && depth[f]) s = &*depth[f];
  if (depthScan) *depthScan = s ? s->scan : std::string();
  return masks->fromDerived(frames[f].derived, s);
}

Analysis analyse(const FrameClassifier& classifier, const FaceTrack& face,
                 std::vector<Points2> registered, const Points2& neutral, const MaskBuilder& masks,
                 DepthPolicy policy, const std::string& modelFile, const Progress& progress,
                 int smoothWindow, int depthSubjects) {
  const Model& model = classifier.model();
  Analysis a;
  a.model = &model;
  a.masks = &masks;
  std::size_t mouth = model.components.size();
  for (std::size_t k = 0; k < model.components.size(); ++k)
    if (model.components[k].component == "mouth") mouth = k;
  std::vector<std::string> mouthClass(face.frames.size());
  std::vector<Eigen::VectorXd> mouthPca(face.frames.size());
  a.frames.resize(face.frames.size());
  if (registered.size() != face.frames.size())
    throw InvalidArgument("registered " + std::to_string(registered.size()) + " frames of face " +
                          std::to_string(face.id) + ", which has " +
                          std::to_string(face.frames.size()));
  if (smoothWindow > 1) {
    // Centred moving average within each run of consecutive tracked frames.
    const std::ptrdiff_t h = smoothWindow / 2, n = static_cast<std::ptrdiff_t>(registered.size());
    std::vector<Points2> smooth = registered;
    for (std::ptrdiff_t f = 0; f < n; ++f) {
      if (registered[static_cast<std::size_t>(f)].empty()) continue;
      std::ptrdiff_t lo = f, hi = f;
      while (lo > f - h && lo > 0 && !registered[static_cast<std::size_t>(lo - 1)].empty() &&
             face.frames[static_cast<std::size_t>(lo - 1)].index ==
                 face.frames[static_cast<std::size_t>(lo)].index - 1)
        --lo;
      while (hi < f + h && hi + 1 < n && !registered[static_cast<std::size_t>(hi + 1)].empty() &&
             face.frames[static_cast<std::size_t>(hi + 1)].index ==
                 face.frames[static_cast<std::size_t>(hi)].index + 1)
        ++hi;
      const std::ptrdiff_t r = std::min(f - lo, hi - f);  // symmetric, so no lag
      Points2& out = smooth[static_cast<std::size_t>(f)];
      for (std::size_t i = 0; i < out.size(); ++i) {
        Point2 sum = Point2::Zero();
        for (std::ptrdiff_t g = f - r; g <= f + r; ++g)
          sum += registered[static_cast<std::size_t>(g)][i];
        out[i] = sum / static_cast<double>(2 * r + 1);
      }
    }
    registered = std::move(smooth);
  }
  for (std::size_t f = 0; f < face.frames.size(); ++f) {
    if (f % 256 == 0) {
      progress.throwIfCancelled();
      progress.report(static_cast<double>(f) / static_cast<double>(face.frames.size()),
                      "classifying frames");
    }
    const TrackFrame& t = face.frames[f];
    FrameAnalysis& fa = a.frames[f];
    fa.index = t.index;
    fa.time = t.time;
    fa.tracked = t.success;
    if (!t.success) continue;
    fa.registered = std::move(registered[f]);
    fa.derived = MaskTopology::standard().derive2D(fa.registered);
    fa.results.resize(model.components.size());
    for (std::size_t k = 0; k < model.components.size(); ++k)
      classifier.componentScores(k, fa.registered, neutral, fa.results[k].scores);
    interpretFrame(model, fa.results);
    for (std::size_t k = 0; k < model.components.size(); ++k) {
      ComponentScores& r = fa.results[k];
      if (k == mouth && r.interpretation.kind != Interpretation::Kind::Unknown) {
        fa.mouthPca = classifier.componentCoordinates(k, fa.registered, neutral);
        mouthClass[f] =
            model.components[k].classes[static_cast<std::size_t>(r.interpretation.first)];
        mouthPca[f] = fa.mouthPca;
      }
    }
  }
  if (model.depthSamples.empty() && std::any_of(mouthClass.begin(), mouthClass.end(),
                                                [](const std::string& s) { return !s.empty(); }))
    throw Error((modelFile.empty() ? std::string("the model") : modelFile) +
                " holds no depth samples of its training scans (trained by an older version, or on "
                "masks without derived vertices): run persona train again");
  for (const auto& c : masks.chooseDepthSamples(mouthClass, mouthPca, policy, depthSubjects))
    a.depth.push_back(masks.meanDepthSample(c));
  progress.report(1.0, "classified");
  return a;
}

FaceShape recoverShape(const FaceTrack& face, const Analysis& a, ShapeSource source,
                       const std::string& who) {
  FaceShape out;
  if (source == ShapeSource::Standard) return out;
  std::vector<Points2> still;
  for (std::size_t f = 0; f < a.frames.size(); ++f) {
    const FrameAnalysis& fa = a.frames[f];
    if (!fa.tracked) continue;
    const bool neutral =
        std::all_of(fa.results.begin(), fa.results.end(), [](const ComponentScores& r) {
          return r.interpretation.kind == Interpretation::Kind::Simple &&
                 r.interpretation.label == "N";
        });
    if (neutral) still.push_back(face.frames[f].points);
  }
  const Points3& k0 = MaskTopology::standard().neutral();
  const MotionShape m = shapeFromMotion(still, Points3(k0.begin(), k0.begin() + ibug::kCount));
  if (!m.recovered) {
    if (source == ShapeSource::Motion)
      throw DataError(who + ": no shape from head motion (--shape head-motion): " + m.reason);
    out.note = "K0's depth, no shape from head motion: " + m.reason;
    return out;
  }
  out.recovered = true;
  out.points = m.points;
  out.frames = m.framesUsed;
  out.spreadDegrees = m.spreadDegrees;
  out.rms = m.rms;
  out.depthChange = m.depthChange;
  out.heldOutRms = m.heldOutRms;
  out.heldOutK0DepthRms = m.heldOutPriorDepthRms;
  return out;
}

FaceAnalysis analyseFace(const FrameClassifier& classifier, const FaceTrack& face,
                         const VideoInfo& video, const FaceOptions& o, const Progress& progress) {
  const Model& model = classifier.model();
  FaceAnalysis out;
  out.masks = std::make_unique<MaskBuilder>(model);
  auto pass = [&](const Points3* head, const Progress& p) {
    RegisteredFace reg = registerFace(face, video, model.reference, o.registration, head);
    out.neutral = estimateNeutral(face, reg, o.neutral, o.neutralMaxSpread);
    out.analysis = analyse(classifier, face, std::move(reg.points), out.neutral.info.points,
                           *out.masks, o.depth, o.modelFile, p, o.smoothWindow, o.depthSubjects);
  };
  const bool again = o.registration == Registration::Pose3D && o.shape != ShapeSource::Standard;
  pass(nullptr, again ? progress.sub(0.0, 0.5) : progress);
  out.shape = recoverShape(face, out.analysis, o.shape, o.who);
  if (!out.shape.recovered) {
    progress.report(1.0, "classified");
    return out;
  }
  out.masks = std::make_unique<MaskBuilder>(model, &out.shape);
  if (again) pass(&out.shape.points, progress.sub(0.5, 1.0));
  out.analysis.masks = out.masks.get();
  return out;
}

}  // namespace persona::detail
