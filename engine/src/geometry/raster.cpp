#include "persona/geometry/raster.h"

#include <Eigen/Geometry>
#include <limits>

namespace persona {

RasterTarget::RasterTarget(RgbImage& image, std::vector<double>& depth, int width, int height)
    : image_(image), depth_(depth) {
  image_.width = width;
  image_.height = height;
  image_.rgb.resize(static_cast<std::size_t>(width) * height * 3);
  depth_.assign(static_cast<std::size_t>(width) * height, -std::numeric_limits<double>::infinity());
  for (int y = 0; y < height; ++y) {
    const double t = static_cast<double>(y) / height;
    const std::uint8_t r = static_cast<std::uint8_t>(70 + 30 * t),
                       g = static_cast<std::uint8_t>(80 + 30 * t),
                       b = static_cast<std::uint8_t>(95 + 25 * t);
    for (int x = 0; x < width; ++x) {
      std::uint8_t* px = image_.pixel(x, y);
      px[0] = r;
      px[1] = g;
      px[2] = b;
    }
  }
}

void RasterTarget::drawTriangle(const OrthoCamera& camera, const Eigen::Vector3d& A,
                                const Eigen::Vector3d& B, const Eigen::Vector3d& C,
                                const Eigen::Vector3f& ca, const Eigen::Vector3f& cb,
                                const Eigen::Vector3f& cc) {
  static const Eigen::Vector3d light = Eigen::Vector3d(-0.35, 0.45, 1.0).normalized();
  const Eigen::Vector3d nrm = (B - A).cross(C - A);
  const double len = nrm.norm();
  if (len < 1e-12) return;
  const Eigen::Vector3d camN = camera.rotation * nrm / len;
  if (camN.z() <= 0.0) return;
  const float shade = static_cast<float>(0.35 + 0.65 * std::max(0.0, camN.dot(light)));
  const Eigen::Vector2d a = camera.project(A), b = camera.project(B), c = camera.project(C);
  const double za = (camera.rotation * A).z(), zb = (camera.rotation * B).z(),
               zc = (camera.rotation * C).z();
  const int w = image_.width;
  rasterTriangle(a, b, c, w, image_.height, [&](int x, int y, double w0, double w1, double w2) {
    const std::size_t k = static_cast<std::size_t>(y) * w + x;
    const double z = w0 * za + w1 * zb + w2 * zc;
    if (z <= depth_[k]) return;
    depth_[k] = z;
    const Eigen::Vector3f col =
        (static_cast<float>(w0) * ca + static_cast<float>(w1) * cb + static_cast<float>(w2) * cc) *
        shade;
    std::uint8_t* px = image_.pixel(x, y);
    for (int ch = 0; ch < 3; ++ch)
      px[ch] = static_cast<std::uint8_t>(std::clamp(col[ch] * 255.0f, 0.0f, 255.0f));
  });
}

}  // namespace persona
