// The Persona stages on files, shared by the CLI and the studio.
#include "persona/persona/pipeline.h"

#include "persona/core/error.h"
#include "persona/mask/mask_topology.h"
#include "persona_internal.h"

namespace persona {

Points2 standardReference() {
  Points2 r;
  const Points3& k0 = MaskTopology::standard().neutral();
  for (int i = 0; i < ibug::kCount; ++i) r.emplace_back(k0[i].x(), k0[i].y());
  return r;
}

std::vector<FaceNeutral> estimateTrackNeutrals(const Track& track, const std::string& trackFile,
                                               const Points2& reference, int face,
                                               const NeutralChoice& choice, Registration mode) {
  std::vector<FaceNeutral> out;
  for (const auto& f : track.faces) {
    if (face >= 0 && f.id != face) continue;
    FaceNeutral n;
    n.id = f.id;
    n.label = f.label;
    n.tracked = f.successCount();
    if (n.tracked > 0)
      n.estimate = estimateNeutral(f, registerFace(f, track.video, reference, mode), choice);
    out.push_back(std::move(n));
  }
  if (out.empty()) throw InvalidArgument(trackFile + " has no face " + std::to_string(face));
  return out;
}

Track readCorrectedTrack(const std::filesystem::path& trackFile,
                         const TrackCorrections* corrections) {
  Track track = readTrack(trackFile);
  if (corrections) track = correctTrack(track, *corrections);
  return track;
}

Track readKeyframesTrack(const std::filesystem::path& trackFile, const DriveResult& keyframes) {
  return readCorrectedTrack(trackFile, keyframes.corrections ? &*keyframes.corrections : nullptr);
}

BuildResult buildPersonaFromFiles(const std::filesystem::path& modelFile,
                                  const std::filesystem::path& trackFile, BuildOptions options,
                                  const Progress& progress, const TrackCorrections* corrections) {
  if (options.modelPath.empty()) options.modelPath = modelFile.string();
  if (options.trackPath.empty()) options.trackPath = trackFile.string();
  options.check();
  const Model model = readModel(modelFile);
  const FrameClassifier fc(model, modelFile.string());
  const Track track = readCorrectedTrack(trackFile, corrections);
  return buildPersona(fc, track, options, progress);
}

DrivenFiles driveFromFiles(const std::filesystem::path& modelFile,
                           const std::filesystem::path& personaFile,
                           const std::filesystem::path& trackFile, DriveOptions options,
                           const Progress& progress, const TrackCorrections* corrections) {
  if (options.personaPath.empty()) options.personaPath = personaFile.string();
  if (options.trackPath.empty()) options.trackPath = trackFile.string();
  options.check();
  DrivenFiles out;
  out.model = readModel(modelFile);
  out.persona = readPersona(personaFile);
  checkSameModel(out.persona, modelIdentity(out.model), personaFile.string());
  const FrameClassifier fc(out.model, modelFile.string());
  const Track track = readCorrectedTrack(trackFile, corrections);
  out.result = drive(fc, out.persona, track, options, progress);
  if (corrections) out.result.corrections = *corrections;
  return out;
}

std::vector<ProjectedFrame> projectTrack(const FrameClassifier& classifier, std::size_t component,
                                         const Track& track, const std::string& trackFile, int face,
                                         const NeutralChoice& choice) {
  const FaceTrack& f = detail::selectFace(track, face, trackFile);
  const Points2& reference = classifier.model().reference;
  const NeutralEstimate neutral = estimateNeutral(f, reference, choice);
  std::vector<ProjectedFrame> out;
  out.reserve(f.frames.size());
  for (const auto& frame : f.frames) {
    ProjectedFrame p;
    p.index = frame.index;
    if (frame.success) {
      const Eigen::VectorXd v = classifier.componentCoordinates(
          component, toReferenceFrame(frame.points, reference), neutral.info.points);
      p.pcs = Eigen::Vector2d(v.size() > 0 ? v(0) : 0.0, v.size() > 1 ? v(1) : 0.0);
    }
    out.push_back(std::move(p));
  }
  return out;
}

}  // namespace persona
