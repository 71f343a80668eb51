#include "persona/avatar/render.h"

#include <algorithm>

namespace persona::avatar {

OrthoCamera faceCamera(const Avatar& avatar, const Binding& binding, int width, int height) {
  const Points3 c = controlPositions(avatar, binding);
  OrthoCamera cam;
  cam.rotation = binding.avatarFromMask.rotation.transpose();
  Eigen::Vector2d lo(1e300, 1e300), hi(-1e300, -1e300);
  for (const auto& p : c) {
    const Eigen::Vector2d q = (cam.rotation * p).head<2>();
    lo = lo.cwiseMin(q);
    hi = hi.cwiseMax(q);
  }
  const Eigen::Vector2d extent = (hi - lo).cwiseMax(1e-9);
  cam.pixelsPerMm = std::min(width / (extent.x() * 1.3), height / (extent.y() * 1.25));
  const Eigen::Vector2d centre = 0.5 * (lo + hi);
  cam.principal = Eigen::Vector2d(width / 2.0, height / 2.0) - cam.pixelsPerMm * flipImageY(centre);
  return cam;
}

AvatarRenderer::AvatarRenderer(const Avatar& avatar, const OrthoCamera& camera, int width,
                               int height)
    : avatar_(avatar), camera_(camera), width_(width), height_(height) {
  if (avatar.colours.rows() == avatar.vertices.rows())
    colours_ = avatar.colours;
  else
    colours_ = Colours::Constant(avatar.vertices.rows(), 3, 0.78f);
}

void AvatarRenderer::render(const Vertices& v, RgbImage& out) {
  RasterTarget target(out, depth_, width_, height_);
  const auto& f = avatar_.triangles;
  for (Eigen::Index t = 0; t < f.rows(); ++t) {
    const int a = f(t, 0), b = f(t, 1), c = f(t, 2);
    target.drawTriangle(camera_, v.row(a).transpose(), v.row(b).transpose(), v.row(c).transpose(),
                        colours_.row(a).transpose(), colours_.row(b).transpose(),
                        colours_.row(c).transpose());
  }
}

}  // namespace persona::avatar
