#include "persona/scan/contour.h"

#include <Eigen/LU>
#include <cmath>
#include <numbers>
#include <opencv2/imgproc.hpp>

#include "persona/core/error.h"

namespace persona {

void ContourOptions::check() const {
  PERSONA_CHECK_OPTION(frontMargin, frontMargin >= 0, "must not be negative");
  PERSONA_CHECK_OPTION(backMargin, backMargin > 0, "must be positive");
  PERSONA_CHECK_OPTION(rays, rays >= 3 && rays <= 360, "must be 3..360");
  PERSONA_CHECK_OPTION(minComponentCells, minComponentCells >= 1, "must be at least 1");
}

namespace {
FaceContour failed(std::string why) {
  FaceContour f;
  f.failure = std::move(why);
  return f;
}
}  // namespace

FaceContour estimateContour(const DepthMap& map, const Point3& noseTip, double zOuterBrow,
                            const ContourOptions& options) {
  options.check();
  const BntGrid& g = map.grid();
  const double zHigh = noseTip.z() + options.frontMargin;
  const double zLow = zOuterBrow - options.backMargin;
  if (!(zLow < zHigh)) return failed("outer brows are in front of the nose tip: no depth band");

  // 1. The depth band, binarised.
  cv::Mat1b band(g.rows, g.cols, uchar(0));
  for (int r = 0; r < g.rows; ++r) {
    uchar* row = band.ptr<uchar>(r);
    for (int c = 0; c < g.cols; ++c) {
      const std::size_t i = g.index(r, c);
      if (!g.isHole(i) && g.z[i] < zHigh && g.z[i] > zLow) row[c] = 1;
    }
  }
  // 2. The component holding the nose tip (or the band cell nearest to it).
  const Point2 seedGrid = map.gridFromScan(noseTip.head<2>());
  cv::Point seed(static_cast<int>(std::lround(seedGrid.x())),
                 static_cast<int>(std::lround(seedGrid.y())));
  cv::Mat1i labels;
  const int count = cv::connectedComponents(band, labels, 8, CV_32S);
  if (count < 2) return failed("no cell of the scan lies in the face depth band");
  int label = 0;
  double best = 1e300;
  const int searchRadius = 8;
  for (int r = std::max(0, seed.y - searchRadius); r <= std::min(g.rows - 1, seed.y + searchRadius);
       ++r)
    for (int c = std::max(0, seed.x - searchRadius);
         c <= std::min(g.cols - 1, seed.x + searchRadius); ++c) {
      const int l = labels(r, c);
      const double d = std::hypot(r - seed.y, c - seed.x);
      if (l > 0 && d < best) {
        best = d;
        label = l;
      }
    }
  if (label == 0) return failed("the nose tip is not inside the face depth band");
  cv::Mat1b component = (labels == label) / 255;
  // 3. Fill the component's inner holes so that only the outer contour remains.
  std::vector<std::vector<cv::Point>> outer;
  cv::findContours(component.clone(), outer, cv::RETR_EXTERNAL, cv::CHAIN_APPROX_NONE);
  cv::Mat1b face(g.rows, g.cols, uchar(0));
  cv::drawContours(face, outer, -1, cv::Scalar(1), cv::FILLED);
  FaceContour out;
  out.faceCells = cv::countNonZero(face);
  if (out.faceCells < options.minComponentCells)
    return failed("face region too small (" + std::to_string(out.faceCells) + " cells)");

  // 4. Sobel edges of the binary image, dilated by a 3x3 ones kernel. A zero border makes
  // a face that touches the grid edge still get an edge there.
  constexpr int kPad = 2;
  cv::Mat1b padded;
  cv::copyMakeBorder(face, padded, kPad, kPad, kPad, kPad, cv::BORDER_CONSTANT, cv::Scalar(0));
  cv::Mat1s gx, gy;
  cv::Sobel(padded, gx, CV_16S, 1, 0, 3);
  cv::Sobel(padded, gy, CV_16S, 0, 1, 3);
  cv::Mat1b edges = (cv::abs(gx) + cv::abs(gy)) > 0;
  cv::Mat1b dilated;
  cv::dilate(edges, dilated, cv::Mat::ones(3, 3, CV_8U));

  // 5. Centroid of the contour pixels.
  const cv::Moments m = cv::moments(dilated, true);
  if (m.m00 <= 0) return failed("no face contour found");
  const Point2 centroid(m.m10 / m.m00 - kPad, m.m01 / m.m00 - kPad);  // grid (col, row)
  const Point2 centroidXY = map.scanFromGrid(centroid);
  out.centroid =
      Point3(centroidXY.x(), centroidXY.y(), map.depthAt(centroidXY).value_or(noseTip.z()));

  // 6. Rays from the centroid, angles measured in the scan frame (x right, y up).
  const Eigen::Matrix2d gridFromScanStep = map.gridStep().inverse();
  const double maxT = std::hypot(dilated.cols, dilated.rows);
  for (int k = 0; k < options.rays; ++k) {
    const double a = 2.0 * std::numbers::pi * k / options.rays;
    Point2 dir = gridFromScanStep * Point2(std::cos(a), std::sin(a));
    dir.normalize();
    double runStart = -1, runEnd = -1, lastStart = -1, lastEnd = -1;
    bool inRun = false;
    for (double t = 0; t <= maxT; t += 0.25) {
      const Point2 p = centroid + t * dir;
      const int c = static_cast<int>(std::lround(p.x())) + kPad;
      const int r = static_cast<int>(std::lround(p.y())) + kPad;
      if (c < 0 || r < 0 || c >= dilated.cols || r >= dilated.rows) break;
      const bool edge = dilated(r, c) != 0;
      if (edge && !inRun) runStart = t;
      if (edge) runEnd = t;
      if (!edge && inRun) {
        lastStart = runStart;
        lastEnd = runEnd;
      }
      inRun = edge;
    }
    if (inRun) {
      lastStart = runStart;
      lastEnd = runEnd;
    }
    if (lastStart < 0) return failed("ray " + std::to_string(k) + " meets no face contour");
    const Point2 hit = centroid + 0.5 * (lastStart + lastEnd) * dir;
    const Point2 xy = map.scanFromGrid(hit);
    std::optional<double> z = map.depthAt(xy);
    if (!z) z = map.nearestDepth(xy, 4.0 * map.cellSize());
    if (!z) return failed("contour point " + std::to_string(k) + " has no depth nearby");
    out.points.emplace_back(xy.x(), xy.y(), *z);
  }
  out.ok = true;
  return out;
}

}  // namespace persona
