#include "persona/learn/features.h"

#include <Eigen/SVD>
#include <cmath>
#include <string>

#include "persona/core/error.h"

namespace persona {

Eigen::VectorXd componentFeatures(const Component& c, const Points2& expression,
                                  const Points2& neutral) {
  if (expression.size() < static_cast<std::size_t>(ibug::kCount) ||
      neutral.size() < static_cast<std::size_t>(ibug::kCount))
    throw InvalidArgument("component '" + c.name + "' needs 68 landmarks, got " +
                          std::to_string(std::min(expression.size(), neutral.size())));
  Eigen::VectorXd f(c.featureCount());
  const Point2 ea = expression[c.anchor];
  const Point2 na = neutral[c.anchor];
  Eigen::Index k = 0;
  for (const std::vector<int>* list : {&c.points, &c.contextPoints})
    for (int p : *list) {
      const Point2 d = (expression[p] - ea) - (neutral[p] - na);
      f[k++] = d.x();
      f[k++] = d.y();
    }
  return f;
}

Points2 xyOf(const Points3& points) {
  Points2 out;
  out.reserve(points.size());
  for (const auto& p : points) out.emplace_back(p.x(), p.y());
  return out;
}

Standardizer Standardizer::fit(const Eigen::MatrixXd& rows) {
  if (rows.rows() == 0) throw InvalidArgument("standardisation needs at least one sample");
  Standardizer s;
  s.mean = rows.colwise().mean().transpose();
  const Eigen::MatrixXd centred = rows.rowwise() - s.mean.transpose();
  s.sd = (centred.array().square().colwise().sum() / static_cast<double>(rows.rows()))
             .sqrt()
             .transpose();
  for (Eigen::Index j = 0; j < s.sd.size(); ++j)
    if (!(s.sd[j] > 1e-12 * std::max(1.0, std::abs(s.mean[j])))) s.sd[j] = 1.0;
  return s;
}

Eigen::VectorXd Standardizer::apply(const Eigen::VectorXd& v) const {
  if (v.size() != mean.size())
    throw InvalidArgument("standardisation expects " + std::to_string(mean.size()) +
                          " features, got " + std::to_string(v.size()));
  return ((v - mean).array() / sd.array()).matrix();
}

Eigen::MatrixXd Standardizer::apply(const Eigen::MatrixXd& rows) const {
  if (rows.cols() != mean.size())
    throw InvalidArgument("standardisation expects " + std::to_string(mean.size()) +
                          " features, got " + std::to_string(rows.cols()));
  return ((rows.rowwise() - mean.transpose()).array().rowwise() / sd.transpose().array()).matrix();
}

std::vector<double> Pca::cumulativeRatio() const {
  std::vector<double> out;
  double sum = 0.0;
  for (Eigen::Index i = 0; i < explainedRatio.size(); ++i) out.push_back(sum += explainedRatio[i]);
  return out;
}

namespace {
Pca fitAll(const Eigen::MatrixXd& rows) {
  if (rows.rows() < 2) throw InvalidArgument("PCA needs at least two samples");
  Pca p;
  p.mean = rows.colwise().mean().transpose();
  const Eigen::MatrixXd centred = rows.rowwise() - p.mean.transpose();
  Eigen::JacobiSVD<Eigen::MatrixXd> svd(centred, Eigen::ComputeThinV);
  const Eigen::Index axes = std::min<Eigen::Index>(rows.rows() - 1, rows.cols());
  const Eigen::VectorXd s = svd.singularValues().head(axes);
  p.explainedVariance = s.array().square() / static_cast<double>(rows.rows() - 1);
  const double total = centred.array().square().sum() / static_cast<double>(rows.rows() - 1);
  p.explainedRatio =
      total > 0 ? Eigen::VectorXd(p.explainedVariance / total) : Eigen::VectorXd::Zero(axes);
  p.basis = svd.matrixV().leftCols(axes).transpose();
  for (Eigen::Index i = 0; i < p.basis.rows(); ++i) {
    Eigen::Index arg = 0;
    p.basis.row(i).cwiseAbs().maxCoeff(&arg);
    if (p.basis(i, arg) < 0) p.basis.row(i) *= -1.0;
  }
  return p;
}
}  // namespace

Pca Pca::fit(const Eigen::MatrixXd& rows, double varianceTarget, int maxDimensions) {
  if (!(varianceTarget > 0.0 && varianceTarget <= 1.0))
    throw InvalidArgument("PCA variance target must be in (0, 1], got " +
                          std::to_string(varianceTarget));
  Pca p = fitAll(rows);
  const auto cum = p.cumulativeRatio();
  int k = static_cast<int>(cum.size());
  for (std::size_t i = 0; i < cum.size(); ++i)
    if (cum[i] >= varianceTarget - 1e-12) {
      k = static_cast<int>(i) + 1;
      break;
    }
  if (maxDimensions > 0) k = std::min(k, maxDimensions);
  k = std::max(k, 1);
  p.basis = p.basis.topRows(k).eval();
  return p;
}

Pca Pca::fitDimensions(const Eigen::MatrixXd& rows, int k) {
  Pca p = fitAll(rows);
  if (k < 1 || k > p.basis.rows())
    throw InvalidArgument("PCA dimension " + std::to_string(k) + " outside 1.." +
                          std::to_string(p.basis.rows()));
  p.basis = p.basis.topRows(k).eval();
  return p;
}

Eigen::VectorXd Pca::project(const Eigen::VectorXd& v) const { return basis * (v - mean); }

Eigen::MatrixXd Pca::project(const Eigen::MatrixXd& rows) const {
  return (rows.rowwise() - mean.transpose()) * basis.transpose();
}

}  // namespace persona
