#pragma once
// Keyframes (persona drive) turned into files for animation tools: a glTF scene of a mesh
// driven by the control mask with the animation as morph targets, and MPEG-4 FAP text files
// (fap.h). README.md "Exports"; the file formats in docs/formats.md.
#include <string>
#include <vector>

#include "persona/core/progress.h"
#include "persona/export/gltf.h"
#include "persona/export/mesh_deformer.h"
#include "persona/persona/drive.h"
#include "persona/persona/persona.h"

namespace persona {

enum class MorphMode {
  // One morph target per Persona mask used by the keyframes (or every mask of the Persona):
  // the mesh deformed by that mask's share of the face (its component, the neutral
  // elsewhere), with weights animated from denseWeights() — one-hot at a keyframe, the
  // interpolation and blend weights between. Exact for deformers linear in the mask's
  // displacement (the standard mask; radial-basis avatars).
  PersonaMasks,
  // One morph target per frame of the dense output (the deformed face of that frame), its
  // weight 1 at its frame and 0 elsewhere, LINEAR in between: exact for any deformer.
  PerFrame,
};
std::string_view toString(MorphMode m);  // "persona-masks", "per-frame"
MorphMode morphModeFromString(std::string_view s);

struct KeyframeSceneOptions {
  MorphMode mode = MorphMode::PersonaMasks;
  int blendWindow = 0;  // as densify()
  bool allMasks =
      false;  // PersonaMasks: a target for every mask of the Persona, not only used ones
  double metresPerUnit = 0.001;  // the mesh is in mm
  void check() const;
};

// What a target of PersonaMasks stands for (in the scene's target order).
struct MaskTargetInfo {
  std::string component, label;
  int maskIndex = 0;
  SourceFrame source;
};

struct KeyframeScene {
  GltfScene scene;
  std::vector<MaskTargetInfo> maskTargets;  // PersonaMasks only
  int frames = 0;
};

// The keyframes must come from this Persona (checkSamePersona()); DataError when the frame
// times do not increase. Reports progress per deformed frame or mask; Cancelled when asked.
KeyframeScene keyframeScene(const DriveResult& keys, const Persona& persona,
                            const MeshDeformer& mesh, const KeyframeSceneOptions& options,
                            const Progress& progress = {});

}  // namespace persona
