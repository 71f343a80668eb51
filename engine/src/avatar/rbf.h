#pragma once
// The avatar layer's one scattered-data interpolant (docs/method.md, "Avatar deformation"):
// radial basis functions φ(r) = r with a linear polynomial, fitted to a subset of points.
// The deformer carries mask displacements with it; the binding fit warps K0 onto picked
// points with it (λ = 0: exact at the points).
#include <Eigen/Core>
#include <vector>

#include "persona/core/landmarks.h"

namespace persona::avatar::rbf {

// One interpolant over a subset of the points: maps the points' values to a position's
// through the row [φ(|v − c_j|)…, 1, v] · M⁻¹ (restricted to the point columns).
struct RbfSystem {
  std::vector<int> controls;
  Eigen::MatrixXd inverse;  // (m + 4) × m
};

// λ adds to the diagonal (smoothing; 0: interpolation).
RbfSystem solveRbf(const Points3& c, std::vector<int> controls, double lambda);
// The weights of every point of `c` (zero outside the system's subset) at position v.
Eigen::RowVectorXd rbfRow(const RbfSystem& s, const Points3& c, const Eigen::Vector3d& v,
                          int pointCount);

}  // namespace persona::avatar::rbf
