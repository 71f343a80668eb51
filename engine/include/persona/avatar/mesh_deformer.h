#pragma once
// An avatar as a mesh the exporters can drive (persona/export/mesh_deformer.h): the avatar
// follows each mask's motion from the Persona's neutral, carried onto the standard mask
// (StandardMaskDeformer, the one home of that rule) and then onto the avatar by its Deformer,
// as the preview shows it.
#include "persona/avatar/avatar.h"
#include "persona/export/mesh_deformer.h"

namespace persona::avatar {

class AvatarMeshDeformer final : public MeshDeformer {
 public:
  // neutral: the Persona's neutral mask. The avatar's vertices are in its own frame.
  AvatarMeshDeformer(const Avatar& avatar, const Binding& binding, Points3 neutral,
                     std::string name = "avatar");
  std::string name() const override { return name_; }
  const Points3& restPositions() const override { return rest_; }
  const std::vector<Triangle>& triangles() const override { return triangles_; }
  Points3 deform(const Points3& mask) const override;

 private:
  Deformer deformer_;
  StandardMaskDeformer toStandard_;
  Points3 rest_;
  std::vector<Triangle> triangles_;
  std::string name_;
};

}  // namespace persona::avatar
