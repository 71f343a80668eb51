#pragma once
// The project's one software renderer: orthographic camera, z-buffered triangle
// rasterisation with per-vertex colours and Lambert shading into an RgbImage. The synthetic
// generator draws its photos with it (engine/src/synth/render.cpp) and the avatar layer its
// frames (persona/avatar/render.h), so both look the same and share one set of fixes.
#include <Eigen/Core>
#include <algorithm>
#include <cmath>
#include <vector>

#include "persona/core/image.h"
#include "persona/core/landmarks.h"

namespace persona {

// Orthographic camera: image pixel = principal + pixelsPerMm · flipY((rotation · p).xy);
// depth (larger is nearer) = (rotation · p).z.
struct OrthoCamera {
  Eigen::Matrix3d rotation = Eigen::Matrix3d::Identity();
  double pixelsPerMm = 2.6;
  Eigen::Vector2d principal{240, 290};
  Eigen::Vector2d project(const Eigen::Vector3d& p) const {
    const Eigen::Vector3d q = rotation * p;
    return principal + pixelsPerMm * flipImageY(q.head<2>());
  }
};

// Calls fn(px, py, w0, w1, w2) for every pixel whose centre lies inside triangle a, b, c
// (pixel coordinates), with its barycentric weights.
template <typename Fn>
void rasterTriangle(const Eigen::Vector2d& a, const Eigen::Vector2d& b, const Eigen::Vector2d& c,
                    int width, int height, Fn&& fn) {
  const double minX = std::max(0.0, std::ceil(std::min({a.x(), b.x(), c.x()}) - 0.5));
  const double maxX = std::min(width - 1.0, std::floor(std::max({a.x(), b.x(), c.x()}) - 0.5));
  const double minY = std::max(0.0, std::ceil(std::min({a.y(), b.y(), c.y()}) - 0.5));
  const double maxY = std::min(height - 1.0, std::floor(std::max({a.y(), b.y(), c.y()}) - 0.5));
  if (minX > maxX || minY > maxY) return;
  const double area = (b.x() - a.x()) * (c.y() - a.y()) - (c.x() - a.x()) * (b.y() - a.y());
  if (std::abs(area) < 1e-12) return;
  for (int py = static_cast<int>(minY); py <= static_cast<int>(maxY); ++py)
    for (int px = static_cast<int>(minX); px <= static_cast<int>(maxX); ++px) {
      const double qx = px + 0.5, qy = py + 0.5;
      const double w0 = ((b.x() - qx) * (c.y() - qy) - (c.x() - qx) * (b.y() - qy)) / area;
      const double w1 = ((c.x() - qx) * (a.y() - qy) - (a.x() - qx) * (c.y() - qy)) / area;
      const double w2 = 1.0 - w0 - w1;
      if (w0 < -1e-9 || w1 < -1e-9 || w2 < -1e-9) continue;
      fn(px, py, w0, w1, w2);
    }
}

// A frame being drawn: the image and its depth buffer.
class RasterTarget {
 public:
  // Sizes the image and fills it with the background (a vertical grey-blue gradient).
  // `depth` is the caller's depth buffer, reused across frames (allocating it per frame made
  // page faults and zero-filling a visible share of the generator's time).
  RasterTarget(RgbImage& image, std::vector<double>& depth, int width, int height);
  // Draws triangle a, b, c (counter-clockwise seen from the camera is front-facing; back faces
  // are culled) with colours ca, cb, cc in [0, 1] interpolated and shaded by a fixed light
  // from the upper left front: colour · (0.35 + 0.65 · max(0, n · l)).
  void drawTriangle(const OrthoCamera& camera, const Eigen::Vector3d& a, const Eigen::Vector3d& b,
                    const Eigen::Vector3d& c, const Eigen::Vector3f& ca, const Eigen::Vector3f& cb,
                    const Eigen::Vector3f& cc);
  RgbImage& image() { return image_; }

 private:
  RgbImage& image_;
  std::vector<double>& depth_;
};

}  // namespace persona
