#include "persona/scan/depth_map.h"

#include <pcl/kdtree/kdtree_flann.h>
#include <pcl/point_cloud.h>
#include <pcl/point_types.h>

#include <Eigen/LU>
#include <cmath>
#include <limits>
#include <opencv2/imgproc.hpp>

#include "persona/core/error.h"

namespace persona {

// The organised cloud (width = cols, height = rows, NaN at holes) and a kd-tree over its
// measured cells' x, y (z set to 0 in the tree's copy), so that a returned index is the cell.
struct DepthMap::Index {
  pcl::PointCloud<pcl::PointXYZ>::Ptr cloud{new pcl::PointCloud<pcl::PointXYZ>};
  pcl::KdTreeFLANN<pcl::PointXYZ> tree{false};  // unsorted results: we take the first only
};

namespace {
constexpr int kNeighbours[8][2] = {{-1, -1}, {-1, 0}, {-1, 1}, {0, -1},
                                   {0, 1},   {1, -1}, {1, 0},  {1, 1}};
}

DepthMap::DepthMap(BntGrid grid) : grid_(std::move(grid)), index_(std::make_unique<Index>()) {
  const std::size_t n = grid_.size();
  filled_.assign(n, 0);
  auto& cloud = *index_->cloud;
  cloud.width = static_cast<std::uint32_t>(grid_.cols);
  cloud.height = static_cast<std::uint32_t>(grid_.rows);
  cloud.is_dense = false;
  cloud.points.resize(n);
  auto indices = std::make_shared<pcl::Indices>();
  indices->reserve(n);
  // Normal equations of the affine raster scan = A (col, row, 1).
  Eigen::Matrix3d ata = Eigen::Matrix3d::Zero();
  Eigen::Matrix<double, 3, 2> atb = Eigen::Matrix<double, 3, 2>::Zero();
  const float nan = std::numeric_limits<float>::quiet_NaN();
  for (int r = 0; r < grid_.rows; ++r)
    for (int c = 0; c < grid_.cols; ++c) {
      const std::size_t i = grid_.index(r, c);
      if (grid_.isHole(i)) {
        cloud.points[i] = pcl::PointXYZ(nan, nan, nan);
        continue;
      }
      cloud.points[i] =
          pcl::PointXYZ(static_cast<float>(grid_.x[i]), static_cast<float>(grid_.y[i]), 0.0f);
      indices->push_back(static_cast<pcl::index_t>(i));
      const Eigen::Vector3d a(c, r, 1.0);
      ata += a * a.transpose();
      atb.col(0) += a * grid_.x[i];
      atb.col(1) += a * grid_.y[i];
    }
  if (indices->size() < 3)
    throw InvalidArgument(
        "depth map needs at least 3 measured cells, found " + std::to_string(indices->size()),
        grid_.imageName);
  Eigen::FullPivLU<Eigen::Matrix3d> lu(ata);
  if (lu.rank() < 3)
    throw InvalidArgument("the measured cells of the depth map lie on one line", grid_.imageName);
  scanFromGrid_ = lu.solve(atb).transpose();
  const Eigen::Matrix2d step = scanFromGrid_.leftCols<2>();
  if (std::abs(step.determinant()) < 1e-12)
    throw InvalidArgument("the depth map's raster is degenerate", grid_.imageName);
  gridStepInverse_ = step.inverse();
  index_->tree.setInputCloud(index_->cloud, indices);
}

DepthMap::~DepthMap() = default;
DepthMap::DepthMap(DepthMap&&) noexcept = default;
DepthMap& DepthMap::operator=(DepthMap&&) noexcept = default;

double DepthMap::cellSize() const {
  return 0.5 * (scanFromGrid_.col(0).norm() + scanFromGrid_.col(1).norm());
}

namespace {
std::size_t nearestMeasured(const pcl::KdTreeFLANN<pcl::PointXYZ>& tree, const Point2& xy,
                            double* distance) {
  pcl::Indices k(1);
  std::vector<float> d2(1);
  const pcl::PointXYZ q(static_cast<float>(xy.x()), static_cast<float>(xy.y()), 0.0f);
  if (tree.nearestKSearch(q, 1, k, d2) < 1)
    throw InvalidArgument("depth map look-up failed (no measured cell)");
  if (distance) *distance = std::sqrt(static_cast<double>(d2[0]));
  return static_cast<std::size_t>(k[0]);
}
}  // namespace

Point2 DepthMap::gridFromScan(const Point2& xy) const {
  const std::size_t i = nearestMeasured(index_->tree, xy, nullptr);
  const Point2 cell(static_cast<double>(i % grid_.cols), static_cast<double>(i / grid_.cols));
  return cell + gridStepInverse_ * (xy - Point2(grid_.x[i], grid_.y[i]));
}

Point2 DepthMap::scanFromGrid(const Point2& colRow) const {
  const int c = static_cast<int>(std::lround(colRow.x()));
  const int r = static_cast<int>(std::lround(colRow.y()));
  if (c >= 0 && r >= 0 && c < grid_.cols && r < grid_.rows) {
    const std::size_t i = grid_.index(r, c);
    if (!grid_.isHole(i))
      return Point2(grid_.x[i], grid_.y[i]) + scanFromGrid_.leftCols<2>() * (colRow - Point2(c, r));
  }
  return scanFromGrid_.leftCols<2>() * colRow + scanFromGrid_.col(2);
}

double DepthMap::distanceToMeasured(const Point2& xy) const {
  double d = 0.0;
  nearestMeasured(index_->tree, xy, &d);
  return d;
}

std::optional<double> DepthMap::depthAt(const Point2& xy) const {
  const Point2 g = gridFromScan(xy);
  const double eps = 1e-9;
  if (g.x() < -eps || g.y() < -eps || g.x() > grid_.cols - 1 + eps || g.y() > grid_.rows - 1 + eps)
    return std::nullopt;
  const int c0 = std::clamp(static_cast<int>(std::floor(g.x())), 0, std::max(0, grid_.cols - 2));
  const int r0 = std::clamp(static_cast<int>(std::floor(g.y())), 0, std::max(0, grid_.rows - 2));
  const double fx = std::clamp(g.x() - c0, 0.0, 1.0), fy = std::clamp(g.y() - r0, 0.0, 1.0);
  double sum = 0.0, weight = 0.0;
  for (int dr = 0; dr <= 1; ++dr)
    for (int dc = 0; dc <= 1; ++dc) {
      const int r = std::min(r0 + dr, grid_.rows - 1), c = std::min(c0 + dc, grid_.cols - 1);
      const double w = (dc ? fx : 1.0 - fx) * (dr ? fy : 1.0 - fy);
      const std::size_t i = grid_.index(r, c);
      if (grid_.isHole(i) || w <= 0.0) continue;
      sum += w * grid_.z[i];
      weight += w;
    }
  if (weight <= 1e-12) return std::nullopt;
  return sum / weight;
}

double DepthMap::nearestMeasuredDepth(const Point2& xy) const {
  return grid_.z[nearestMeasured(index_->tree, xy, nullptr)];
}

std::optional<double> DepthMap::nearestDepth(const Point2& xy, double maxDistance) const {
  const Point2 g = gridFromScan(xy);
  const int radius = static_cast<int>(std::ceil(maxDistance / cellSize()));
  const int c0 = static_cast<int>(std::lround(g.x())), r0 = static_cast<int>(std::lround(g.y()));
  double best = std::numeric_limits<double>::infinity();
  std::optional<double> z;
  for (int r = std::max(0, r0 - radius); r <= std::min(grid_.rows - 1, r0 + radius); ++r)
    for (int c = std::max(0, c0 - radius); c <= std::min(grid_.cols - 1, c0 + radius); ++c) {
      const std::size_t i = grid_.index(r, c);
      if (grid_.isHole(i)) continue;
      const double d = (Point2(grid_.x[i], grid_.y[i]) - xy).norm();
      if (d <= maxDistance && d < best) {
        best = d;
        z = grid_.z[i];
      }
    }
  return z;
}

std::vector<std::uint8_t> DepthMap::hullMask(const Points2& polygon) const {
  std::vector<std::uint8_t> mask(grid_.size(), 0);
  if (polygon.size() < 3) return mask;
  std::vector<cv::Point2f> pts;
  pts.reserve(polygon.size());
  for (const auto& p : polygon) {
    if (!p.allFinite()) throw InvalidArgument("hole-filling polygon has a non-finite point");
    const Point2 g = gridFromScan(p);
    pts.emplace_back(static_cast<float>(g.x()), static_cast<float>(g.y()));
  }
  std::vector<cv::Point2f> hull;
  cv::convexHull(pts, hull);
  // Sub-cell precision: fillConvexPoly takes fixed-point vertices with 'shift' fraction bits.
  constexpr int kShift = 8;
  std::vector<cv::Point> fixedHull;
  for (const auto& h : hull)
    fixedHull.emplace_back(static_cast<int>(std::lround(h.x * (1 << kShift))),
                           static_cast<int>(std::lround(h.y * (1 << kShift))));
  cv::Mat1b m(grid_.rows, grid_.cols, mask.data());
  cv::fillConvexPoly(m, fixedHull, cv::Scalar(1), cv::LINE_8, kShift);
  return mask;
}

HoleFillReport DepthMap::fillHoles(const Points2& polygon) {
  HoleFillReport report;
  const std::vector<std::uint8_t> inside = hullMask(polygon);
  const int rows = grid_.rows, cols = grid_.cols;
  // 0: not a hole to fill (or not yet reached), 1: queued for a wave.
  std::vector<std::uint8_t> queued(grid_.size(), 0);
  auto touchesKnown = [&](int r, int c) {
    for (const auto& d : kNeighbours) {
      const int rr = r + d[0], cc = c + d[1];
      if (rr >= 0 && cc >= 0 && rr < rows && cc < cols && !grid_.isHole(grid_.index(rr, cc)))
        return true;
    }
    return false;
  };
  std::vector<std::size_t> frontier;
  for (int r = 0; r < rows; ++r)
    for (int c = 0; c < cols; ++c) {
      const std::size_t i = grid_.index(r, c);
      if (!inside[i] || !grid_.isHole(i)) continue;
      ++report.holesInRegion;
      if (touchesKnown(r, c)) {
        queued[i] = 1;
        frontier.push_back(i);
      }
    }
  const Eigen::Matrix2d step = scanFromGrid_.leftCols<2>();
  struct Value {
    double x, y, z;
  };
  std::vector<Value> values;
  std::vector<std::size_t> next;
  while (!frontier.empty()) {
    ++report.waves;
    values.resize(frontier.size());
    // All values of a wave come from cells known before it (order-independent).
    for (std::size_t k = 0; k < frontier.size(); ++k) {
      const std::size_t i = frontier[k];
      const int r = static_cast<int>(i / cols), c = static_cast<int>(i % cols);
      double sx = 0, sy = 0, sz = 0;
      int n = 0;
      for (const auto& d : kNeighbours) {
        const int rr = r + d[0], cc = c + d[1];
        if (rr < 0 || cc < 0 || rr >= rows || cc >= cols) continue;
        const std::size_t j = grid_.index(rr, cc);
        if (grid_.isHole(j)) continue;
        const Point2 p = Point2(grid_.x[j], grid_.y[j]) - step * Point2(d[1], d[0]);
        sx += p.x();
        sy += p.y();
        sz += grid_.z[j];
        ++n;
      }
      values[k] = {sx / n, sy / n, sz / n};
    }
    next.clear();
    for (std::size_t k = 0; k < frontier.size(); ++k) {
      const std::size_t i = frontier[k];
      grid_.x[i] = values[k].x;
      grid_.y[i] = values[k].y;
      grid_.z[i] = values[k].z;
      filled_[i] = 1;
      ++report.filled;
    }
    for (const std::size_t i : frontier) {
      const int r = static_cast<int>(i / cols), c = static_cast<int>(i % cols);
      for (const auto& d : kNeighbours) {
        const int rr = r + d[0], cc = c + d[1];
        if (rr < 0 || cc < 0 || rr >= rows || cc >= cols) continue;
        const std::size_t j = grid_.index(rr, cc);
        if (inside[j] && grid_.isHole(j) && !queued[j]) {
          queued[j] = 1;
          next.push_back(j);
        }
      }
    }
    frontier.swap(next);
  }
  report.left = report.holesInRegion - report.filled;
  return report;
}

}  // namespace persona
