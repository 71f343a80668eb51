#pragma once
// Per-component features (docs/method.md, "Features"; thesis §4.1.5): anchored x, y displacement
// of an expression from the same subject's neutral, z-scored with training statistics and
// projected on a per-component PCA. Rows of a matrix are samples, columns are features.
#include <Eigen/Core>
#include <vector>

#include "persona/core/landmarks.h"
#include "persona/learn/components.h"

namespace persona {

// The component's feature vector: for each of c.points then c.contextPoints p (in order), x then y
// of (expr[p] - expr[anchor]) - (neutral[p] - neutral[anchor]). Both sets are in the same frame
// (the mask frame) and hold at least 68 points; InvalidArgument otherwise.
Eigen::VectorXd componentFeatures(const Component& c, const Points2& expression,
                                  const Points2& neutral);

// x, y of the first 68 points of a 3D point list.
Points2 xyOf(const Points3& points);

// Element-wise z-score: (v - mean) / sd with the population standard deviation (ddof 0);
// an element without variance keeps sd = 1, so it maps to 0 (as scikit-learn's
// StandardScaler does).
struct Standardizer {
  Eigen::VectorXd mean;
  Eigen::VectorXd sd;

  // InvalidArgument when 'rows' has no row.
  static Standardizer fit(const Eigen::MatrixXd& rows);
  Eigen::VectorXd apply(const Eigen::VectorXd& v) const;
  Eigen::MatrixXd apply(const Eigen::MatrixXd& rows) const;
};

// Principal component analysis by SVD of the centred data. Sign convention: in each basis
// vector the entry of largest magnitude is positive (so results are reproducible).
struct Pca {
  Eigen::VectorXd mean;   // d
  Eigen::MatrixXd basis;  // k x d, rows are unit principal axes, by decreasing variance
  // Of ALL min(n-1, d) axes, not only the kept k: variance s²/(n-1) and its ratio to the total.
  Eigen::VectorXd explainedVariance;
  Eigen::VectorXd explainedRatio;

  int dimensions() const { return static_cast<int>(basis.rows()); }
  // Cumulative explained ratio of the first k axes (k in 1..explainedRatio.size()).
  std::vector<double> cumulativeRatio() const;

  // Keeps the smallest k whose cumulative ratio reaches 'varianceTarget' (in (0, 1]);
  // 'maxDimensions' > 0 caps k. Needs at least 2 rows; InvalidArgument otherwise.
  static Pca fit(const Eigen::MatrixXd& rows, double varianceTarget, int maxDimensions = 0);
  // Keeps exactly k axes (k <= available axes).
  static Pca fitDimensions(const Eigen::MatrixXd& rows, int k);

  Eigen::VectorXd project(const Eigen::VectorXd& v) const;
  Eigen::MatrixXd project(const Eigen::MatrixXd& rows) const;
};

}  // namespace persona
