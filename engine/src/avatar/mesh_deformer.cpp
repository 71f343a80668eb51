#include "persona/avatar/mesh_deformer.h"

namespace persona::avatar {

namespace {
Points3 toPoints(const Vertices& v) {
  Points3 p(static_cast<std::size_t>(v.rows()));
  for (Eigen::Index i = 0; i < v.rows(); ++i) p[static_cast<std::size_t>(i)] = v.row(i).transpose();
  return p;
}
}  // namespace

AvatarMeshDeformer::AvatarMeshDeformer(const Avatar& avatar, const Binding& binding,
                                       Points3 neutral, std::string name)
    : deformer_(avatar, binding),
      toStandard_(std::move(neutral)),
      rest_(toPoints(avatar.vertices)),
      name_(std::move(name)) {
  triangles_.reserve(static_cast<std::size_t>(avatar.triangles.rows()));
  for (Eigen::Index t = 0; t < avatar.triangles.rows(); ++t)
    triangles_.push_back({avatar.triangles(t, 0), avatar.triangles(t, 1), avatar.triangles(t, 2)});
}

Points3 AvatarMeshDeformer::deform(const Points3& mask) const {
  return toPoints(deformer_.deform(toStandard_.deform(mask)));
}

}  // namespace persona::avatar
