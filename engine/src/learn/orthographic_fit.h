#pragma once
// The scaled orthographic camera that the head pose (pose.cpp) and the shape from motion
// (shape_from_motion.cpp) both fit: upright image points p ≈ s · R₂ · X + t, R₂ two
// orthonormal rows, by the least-squares affine map of the model points onto the image points
// made a scaled rotation by its SVD (s: the mean of its two singular values). Private to the
// learn layer.
#include <Eigen/Geometry>
#include <Eigen/LU>
#include <Eigen/SVD>
#include <cmath>
#include <optional>
#include <vector>

#include "persona/core/landmarks.h"

namespace persona::detail {

struct OrthographicCamera {
  Eigen::Matrix<double, 2, 3> rows;  // R₂
  double scale = 0.0;                // s
  Eigen::Vector2d t;                 // where the model's origin is seen (upright pixels)
  double rms = 0.0;                  // over the points fitted, pixels
  Eigen::Matrix<double, 2, 3> m() const { return scale * rows; }
  // The third row of the rotation: the direction the model is seen along.
  Eigen::Vector3d view() const {
    return rows.row(0).transpose().cross(rows.row(1).transpose()).normalized();
  }
};

// 'upright' and 'model' paired point by point (as many of each); 'use', when given (as many
// entries), marks the pairs to fit on, and 'rms' is then over those. nullopt when the points
// fitted are degenerate (coplanar or fewer than four) or the fit is not finite.
inline std::optional<OrthographicCamera> fitOrthographic(const Points2& upright,
                                                         const Points3& model,
                                                         const std::vector<char>* use = nullptr) {
  const std::size_t all = model.size();
  if (all == 0 || upright.size() != all || (use && use->size() != all)) return std::nullopt;
  auto used = [&](std::size_t i) { return !use || (*use)[i]; };
  std::size_t n = 0;
  Eigen::Vector2d pc = Eigen::Vector2d::Zero();
  Eigen::Vector3d xc = Eigen::Vector3d::Zero();
  for (std::size_t i = 0; i < all; ++i)
    if (used(i)) pc += upright[i], xc += model[i], ++n;
  if (n < 4) return std::nullopt;
  pc /= static_cast<double>(n);
  xc /= static_cast<double>(n);
  Eigen::Matrix3d xx = Eigen::Matrix3d::Zero();
  Eigen::Matrix<double, 2, 3> px = Eigen::Matrix<double, 2, 3>::Zero();
  for (std::size_t i = 0; i < all; ++i) {
    if (!used(i)) continue;
    const Eigen::Vector3d x = model[i] - xc;
    xx += x * x.transpose();
    px += (upright[i] - pc) * x.transpose();
  }
  if (std::abs(xx.determinant()) < 1e-9) return std::nullopt;
  const Eigen::JacobiSVD<Eigen::Matrix<double, 2, 3>> svd(
      px * xx.inverse(), Eigen::ComputeFullU | Eigen::ComputeFullV);
  OrthographicCamera c;
  c.scale = svd.singularValues().mean();
  if (!(c.scale > 0) || !std::isfinite(c.scale)) return std::nullopt;
  c.rows = svd.matrixU() * svd.matrixV().leftCols<2>().transpose();
  c.t = pc - c.m() * xc;
  double sum = 0.0;
  for (std::size_t i = 0; i < all; ++i)
    if (used(i)) sum += (c.m() * model[i] + c.t - upright[i]).squaredNorm();
  c.rms = std::sqrt(sum / static_cast<double>(n));
  if (!std::isfinite(c.rms) || !c.rows.allFinite()) return std::nullopt;
  return c;
}

}  // namespace persona::detail
