#include "avatar/rbf.h"

#include <Eigen/Dense>

namespace persona::avatar::rbf {

RbfSystem solveRbf(const Points3& c, std::vector<int> controls, double lambda) {
  const int m = static_cast<int>(controls.size());
  Eigen::MatrixXd M = Eigen::MatrixXd::Zero(m + 4, m + 4);
  for (int i = 0; i < m; ++i) {
    for (int j = 0; j < m; ++j) M(i, j) = (c[controls[i]] - c[controls[j]]).norm();
    M(i, i) += lambda;
    M(i, m) = M(m, i) = 1.0;
    for (int d = 0; d < 3; ++d) M(i, m + 1 + d) = M(m + 1 + d, i) = c[controls[i]][d];
  }
  RbfSystem s;
  s.controls = std::move(controls);
  s.inverse = M.fullPivLu().inverse().leftCols(m);
  return s;
}

Eigen::RowVectorXd rbfRow(const RbfSystem& s, const Points3& c, const Eigen::Vector3d& v,
                          int pointCount) {
  const int m = static_cast<int>(s.controls.size());
  Eigen::RowVectorXd h(m + 4);
  for (int i = 0; i < m; ++i) h(i) = (v - c[s.controls[i]]).norm();
  h(m) = 1.0;
  h.tail<3>() = v.transpose();
  const Eigen::RowVectorXd g = h * s.inverse;
  Eigen::RowVectorXd row = Eigen::RowVectorXd::Zero(pointCount);
  for (int i = 0; i < m; ++i) row(s.controls[i]) = g(i);
  return row;
}

}  // namespace persona::avatar::rbf
