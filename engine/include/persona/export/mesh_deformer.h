#pragma once
// What an export needs of a mesh driven by the control mask: its rest shape, its triangles and
// its vertices for a given 95-vertex mask. The standard control mask K0 is one such mesh
// (StandardMaskDeformer); an avatar bound to the mask is another (its deformer implements
// this interface), so that the exporters never depend on how a mesh follows the mask.
#include <string>
#include <vector>

#include "persona/core/landmarks.h"
#include "persona/mask/mask_topology.h"

namespace persona {

class MeshDeformer {
 public:
  virtual ~MeshDeformer() = default;
  virtual std::string name() const = 0;
  // mm, the mask frame (x = the face's left, y up, z towards the viewer).
  virtual const Points3& restPositions() const = 0;
  virtual const std::vector<Triangle>& triangles() const = 0;
  // The mesh's vertices for a 95-vertex mask of the Persona (K0's frame). The deformer knows
  // the neutral mask the displacement is taken from: deform(neutral) == restPositions().
  virtual Points3 deform(const Points3& mask) const = 0;
};

// The standard control mask K0 as the mesh: its 95 vertices move by the mask's displacement
// from `neutral` (the Persona's neutral mask), deform(m) = K0 + (m − neutral), so the actor's
// expressions are carried onto the standard face that animators retarget from.
class StandardMaskDeformer final : public MeshDeformer {
 public:
  // InvalidArgument unless neutral has the standard mask's vertex count.
  explicit StandardMaskDeformer(Points3 neutral);
  std::string name() const override { return "standard-mask"; }
  const Points3& restPositions() const override;
  const std::vector<Triangle>& triangles() const override;
  Points3 deform(const Points3& mask) const override;

 private:
  Points3 neutral_;
};

}  // namespace persona
