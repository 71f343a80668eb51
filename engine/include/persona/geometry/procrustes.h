#pragma once
// Similarity transforms and Procrustes analysis (thesis §3.6), reflection forbidden.
//
// Naming: a transform called b_from_a maps points given in frame a into frame b:
// p_b = scale * rotation * p_a + translation.
#include <Eigen/Core>
#include <vector>

#include "persona/core/landmarks.h"

namespace persona {

template <int D>
struct Similarity {
  using Vec = Eigen::Matrix<double, D, 1>;
  using Mat = Eigen::Matrix<double, D, D>;
  double scale = 1.0;
  Mat rotation = Mat::Identity();
  Vec translation = Vec::Zero();

  Vec apply(const Vec& p) const { return scale * (rotation * p) + translation; }
  Similarity inverse() const {
    Similarity inv;
    inv.scale = 1.0 / scale;
    inv.rotation = rotation.transpose();
    inv.translation = -(inv.scale * (inv.rotation * translation));
    return inv;
  }
  // (this ∘ other)(p) = this(other(p))
  Similarity compose(const Similarity& other) const {
    Similarity c;
    c.scale = scale * other.scale;
    c.rotation = rotation * other.rotation;
    c.translation = scale * (rotation * other.translation) + translation;
    return c;
  }
  EIGEN_MAKE_ALIGNED_OPERATOR_NEW
};
using Similarity2 = Similarity<2>;
using Similarity3 = Similarity<3>;

template <int D>
struct ProcrustesFit {
  Similarity<D> to_from_from;  // maps the 'from' set onto the 'to' set
  double rms = 0.0;            // root-mean-square distance after the fit, in 'to' units
  double maxError = 0.0;       // largest point distance after the fit
  // Normalised residual ε² = Σ‖T(x)−y‖² / Σ‖y−ȳ‖², in [0, 1]: 0 is a perfect fit.
  double normalizedResidual = 0.0;
  EIGEN_MAKE_ALIGNED_OPERATOR_NEW
};

// Least-squares similarity (rotation, translation, uniform scale; det R = +1) taking
// from[i] to to[i]. Needs at least D non-collinear pairs; InvalidArgument otherwise.
ProcrustesFit<2> procrustes(const Points2& from, const Points2& to);
ProcrustesFit<3> procrustes(const Points3& from, const Points3& to);

}  // namespace persona
