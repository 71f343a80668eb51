#include "persona/geometry/procrustes.h"

#include <Eigen/Geometry>
#include <Eigen/SVD>
#include <cmath>

#include "persona/core/error.h"

namespace persona {

namespace {
template <int D, typename Points>
ProcrustesFit<D> fit(const Points& from, const Points& to) {
  if (from.size() != to.size())
    throw InvalidArgument("Procrustes needs the same number of points in both sets (" +
                          std::to_string(from.size()) + " vs " + std::to_string(to.size()) + ")");
  const auto n = static_cast<Eigen::Index>(from.size());
  if (n < D) throw InvalidArgument("Procrustes needs at least " + std::to_string(D) + " points");
  Eigen::Matrix<double, D, Eigen::Dynamic> src(D, n), dst(D, n);
  for (Eigen::Index i = 0; i < n; ++i) {
    if (!from[i].allFinite() || !to[i].allFinite())
      throw InvalidArgument("Procrustes point " + std::to_string(i) + " is not finite");
    src.col(i) = from[i];
    dst.col(i) = to[i];
  }
  const Eigen::Matrix<double, D, 1> srcMean = src.rowwise().mean();
  const double spread = (src.colwise() - srcMean).squaredNorm();
  if (spread <= 1e-18) throw InvalidArgument("Procrustes source points are all the same");
  // Eigen's Umeyama: least-squares similarity with det(R) = +1 (reflection corrected).
  const Eigen::Matrix<double, D + 1, D + 1> T = Eigen::umeyama(src, dst, true);
  ProcrustesFit<D> out;
  const Eigen::Matrix<double, D, D> sR = T.template topLeftCorner<D, D>();
  out.to_from_from.scale = std::pow(std::abs(sR.determinant()), 1.0 / D);
  out.to_from_from.rotation = sR / out.to_from_from.scale;
  out.to_from_from.translation = T.template topRightCorner<D, 1>();
  const Eigen::Matrix<double, D, 1> dstMean = dst.rowwise().mean();
  double ss = 0.0, total = 0.0, worst = 0.0;
  for (Eigen::Index i = 0; i < n; ++i) {
    const double e2 = (out.to_from_from.apply(src.col(i)) - dst.col(i)).squaredNorm();
    ss += e2;
    worst = std::max(worst, e2);
    total += (dst.col(i) - dstMean).squaredNorm();
  }
  out.rms = std::sqrt(ss / static_cast<double>(n));
  out.maxError = std::sqrt(worst);
  out.normalizedResidual = total > 0 ? std::min(1.0, ss / total) : 0.0;
  return out;
}
}  // namespace

ProcrustesFit<2> procrustes(const Points2& from, const Points2& to) { return fit<2>(from, to); }
ProcrustesFit<3> procrustes(const Points3& from, const Points3& to) { return fit<3>(from, to); }

}  // namespace persona
