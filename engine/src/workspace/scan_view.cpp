#include "persona/workspace/scan_view.h"

#include <pcl/kdtree/kdtree_flann.h>
#include <pcl/point_cloud.h>
#include <pcl/point_types.h>

#include <algorithm>
#include <opencv2/imgproc.hpp>

#include "persona/core/error.h"
#include "persona/core/pts.h"
#include "persona/mask/mask_topology.h"
#include "persona/prep/work_folder.h"

namespace persona {

struct ScanView::Index {
  pcl::KdTreeFLANN<pcl::PointXYZ> byPixel;  // (U·w, V·h, 0)
  pcl::KdTreeFLANN<pcl::PointXYZ> byXY;     // (x, y, 0)
  std::vector<std::uint32_t> cells;         // tree point → grid index

  static std::optional<std::size_t> nearest(const pcl::KdTreeFLANN<pcl::PointXYZ>& tree,
                                            const std::vector<std::uint32_t>& cells,
                                            const Point2& q) {
    if (cells.empty()) return std::nullopt;
    std::vector<int> k(1);
    std::vector<float> d(1);
    const pcl::PointXYZ p(static_cast<float>(q.x()), static_cast<float>(q.y()), 0.f);
    if (tree.nearestKSearch(p, 1, k, d) < 1) return std::nullopt;
    return cells[static_cast<std::size_t>(k[0])];
  }
};

namespace {
int imageWidth(const ScanView& v) { return v.image.empty() ? 1000 : v.image.width; }
int imageHeight(const ScanView& v) { return v.image.empty() ? 1000 : v.image.height; }
}  // namespace

Point3 ScanView::cellPoint(std::size_t c) const { return {grid.x[c], grid.y[c], grid.z[c]}; }
Point2 ScanView::cellPixel(std::size_t c) const {
  return {grid.u[c] * imageWidth(*this), grid.v[c] * imageHeight(*this)};
}
std::optional<std::size_t> ScanView::nearestToPixel(const Point2& pixel) const {
  return index ? Index::nearest(index->byPixel, index->cells, pixel) : std::nullopt;
}
std::optional<std::size_t> ScanView::nearestToXY(const Point2& xy) const {
  return index ? Index::nearest(index->byXY, index->cells, xy) : std::nullopt;
}
Point2 ScanView::pixelOf(const Point3& p) const {
  const auto c = nearestToXY(p.head<2>());
  return c ? cellPixel(*c) : flipImageY(p.head<2>());
}
std::optional<Point3> ScanView::snapPixel(const Point2& pixel) const {
  const auto c = nearestToPixel(pixel);
  if (!c) return std::nullopt;
  return cellPoint(*c);
}

void ScanView::applyReview(const ScanReview& review) {
  landmarks = automaticLandmarks;
  contour = automaticContour;
  landmarkCorrected.assign(landmarks.size(), false);
  contourCorrected.assign(contour.size(), false);
  for (const auto& [i, p] : review.landmarks) {
    if (i < 0 || i >= ibug::kCount) continue;
    if (landmarks.empty()) {
      landmarks.assign(ibug::kCount, Point3::Constant(std::numeric_limits<double>::quiet_NaN()));
      landmarkCorrected.assign(ibug::kCount, false);
    }
    landmarks[static_cast<std::size_t>(i)] = p;
    landmarkCorrected[static_cast<std::size_t>(i)] = true;
  }
  for (const auto& [i, p] : review.contour) {
    if (i < 0 || i >= kContourPoints || contour.empty()) continue;
    contour[static_cast<std::size_t>(i)] = p;
    contourCorrected[static_cast<std::size_t>(i)] = true;
  }
  if (result) {
    mask = result->mask;
    for (std::size_t i = 0; i < landmarks.size() && i < mask.size(); ++i)
      if (landmarkCorrected[i]) mask[i] = landmarks[i];
    rederiveMask();
  } else {
    mask.clear();
  }
}

void ScanView::rederiveMask() {
  const MaskTopology& topology = MaskTopology::standard();
  if (static_cast<int>(mask.size()) != topology.vertexCount() ||
      landmarks.size() != static_cast<std::size_t>(ibug::kCount))
    return;
  bool anyCorrected = false;
  for (bool c : landmarkCorrected) anyCorrected = anyCorrected || c;
  if (!anyCorrected) return;
  // The derivation rules on the corrected 68 points; depth from the surface under them.
  Points2 xy68;
  for (const auto& p : landmarks) xy68.push_back(p.head<2>());
  const Points2 xy = topology.derive2D(xy68);
  const auto& vertices = topology.vertices();
  for (std::size_t i = ibug::kCount; i < mask.size(); ++i) {
    bool uses = false;
    for (const auto* terms : {&vertices[i].x, &vertices[i].y})
      for (const auto& t : *terms)
        uses = uses || landmarkCorrected[static_cast<std::size_t>(t.ibug)];
    if (!uses) continue;
    const auto cell = nearestToXY(xy[i]);
    mask[i] = Point3(xy[i].x(), xy[i].y(), cell ? grid.z[*cell] : mask[i].z());
  }
}

namespace {

// Background cells with surface on both sides of their row and of their column, and a
// position interpolated linearly between those neighbours (mean of the two directions).
void findHoles(ScanView& v) {
  const BntGrid& g = v.grid;
  const int R = g.rows, C = g.cols;
  auto valid = [&](int r, int c) { return !g.isHole(g.index(r, c)); };
  std::vector<int> left(g.size(), -1), right(g.size(), -1), up(g.size(), -1), down(g.size(), -1);
  for (int r = 0; r < R; ++r) {
    int last = -1;
    for (int c = 0; c < C; ++c) {
      if (valid(r, c))
        last = c;
      else
        left[g.index(r, c)] = last;
    }
    last = -1;
    for (int c = C - 1; c >= 0; --c) {
      if (valid(r, c))
        last = c;
      else
        right[g.index(r, c)] = last;
    }
  }
  for (int c = 0; c < C; ++c) {
    int last = -1;
    for (int r = 0; r < R; ++r) {
      if (valid(r, c))
        last = r;
      else
        up[g.index(r, c)] = last;
    }
    last = -1;
    for (int r = R - 1; r >= 0; --r) {
      if (valid(r, c))
        last = r;
      else
        down[g.index(r, c)] = last;
    }
  }
  auto lerp = [&](std::size_t a, std::size_t b, double t) {
    const Point3 pa(g.x[a], g.y[a], g.z[a]), pb(g.x[b], g.y[b], g.z[b]);
    return Point3(pa + t * (pb - pa));
  };
  for (int r = 0; r < R; ++r)
    for (int c = 0; c < C; ++c) {
      const std::size_t i = g.index(r, c);
      if (valid(r, c) || left[i] < 0 || right[i] < 0 || up[i] < 0 || down[i] < 0) continue;
      const Point3 h = lerp(g.index(r, left[i]), g.index(r, right[i]),
                            double(c - left[i]) / double(right[i] - left[i]));
      const Point3 w =
          lerp(g.index(up[i], c), g.index(down[i], c), double(r - up[i]) / double(down[i] - up[i]));
      v.holes.push_back(static_cast<std::uint32_t>(i));
      v.holePositions.push_back(0.5 * (h + w));
    }
}

void markHull(ScanView& v) {
  v.holeInHull.assign(v.holes.size(), false);
  const Points3& outline = v.mask.empty() ? v.landmarks : v.mask;
  std::vector<cv::Point2f> pts;
  for (const auto& p : outline)
    if (p.allFinite()) pts.emplace_back(static_cast<float>(p.x()), static_cast<float>(p.y()));
  if (pts.size() < 3) return;
  std::vector<cv::Point2f> hull;
  cv::convexHull(pts, hull);
  for (std::size_t k = 0; k < v.holes.size(); ++k) {
    const auto& p = v.holePositions[k];
    v.holeInHull[k] =
        cv::pointPolygonTest(hull, cv::Point2f(float(p.x()), float(p.y())), false) >= 0;
  }
}

template <typename F>
void tryPart(ScanView& v, F&& f) {
  try {
    f();
  } catch (const Error& e) {
    v.warnings.push_back(e.what());
  }
}

}  // namespace

ScanView loadScanView(const ScanFiles& files, const std::filesystem::path& workFolder,
                      const Progress& progress) {
  ScanView v;
  v.files = files;
  if (files.bnt.empty()) throw IoError("the scan has no .bnt file", files.id.stem());
  v.grid = readBnt(files.bnt);
  progress.report(0.3, "surface");
  progress.throwIfCancelled();
  if (!files.png.empty()) tryPart(v, [&] { v.image = readImage(files.png); });
  if (!files.lm2.empty()) tryPart(v, [&] { v.hand2 = readLm2(files.lm2); });
  if (!files.lm3.empty()) tryPart(v, [&] { v.hand3 = readLm3(files.lm3).points; });
  if (!workFolder.empty()) {
    const auto f = WorkFolder(workFolder).scanFile(files.id);
    std::error_code ec;
    if (std::filesystem::exists(f, ec)) tryPart(v, [&] { v.result = readScanResult(f); });
  }
  progress.report(0.5, "photo and landmarks");
  progress.throwIfCancelled();

  // Surface cells, colours and the look-up trees.
  const BntGrid& g = v.grid;
  auto index = std::make_shared<ScanView::Index>();
  auto byPixel = std::make_shared<pcl::PointCloud<pcl::PointXYZ>>();
  auto byXY = std::make_shared<pcl::PointCloud<pcl::PointXYZ>>();
  v.valid.reserve(g.size());
  byPixel->reserve(g.size());
  byXY->reserve(g.size());
  double zLow = std::numeric_limits<double>::max(), zHigh = std::numeric_limits<double>::lowest();
  for (std::size_t i = 0; i < g.size(); ++i) {
    if (g.isHole(i)) continue;
    v.valid.push_back(static_cast<std::uint32_t>(i));
    zLow = std::min(zLow, g.z[i]);
    zHigh = std::max(zHigh, g.z[i]);
  }
  if (v.valid.empty()) {
    v.warnings.push_back(files.bnt.string() + ": no valid surface cell");
  } else {
    v.zLow = zLow;
    v.zHigh = zHigh > zLow ? zHigh : zLow + 1.0;
  }
  v.colors.resize(v.valid.size() * 3, 160);
  for (std::size_t k = 0; k < v.valid.size(); ++k) {
    const std::size_t i = v.valid[k];
    const Point2 px = v.cellPixel(i);
    byPixel->push_back(pcl::PointXYZ(float(px.x()), float(px.y()), 0.f));
    byXY->push_back(pcl::PointXYZ(float(g.x[i]), float(g.y[i]), 0.f));
    if (!v.image.empty()) {
      const int x = std::clamp(static_cast<int>(px.x()), 0, v.image.width - 1);
      const int y = std::clamp(static_cast<int>(px.y()), 0, v.image.height - 1);
      std::copy_n(v.image.pixel(x, y), 3, v.colors.data() + 3 * k);
    }
  }
  index->cells = v.valid;
  if (!v.valid.empty()) {
    index->byPixel.setInputCloud(byPixel);
    index->byXY.setInputCloud(byXY);
  }
  v.index = index;
  progress.report(0.8, "look-up");
  progress.throwIfCancelled();

  // Automatic landmarks: preprocessing's, else the tracker's .pts snapped to the surface.
  if (v.result && v.result->landmarks.size() == static_cast<std::size_t>(ibug::kCount)) {
    v.automaticLandmarks = v.result->landmarks;
    v.automaticContour = v.result->contour;
    v.landmarkSource = LandmarkSource::Preprocessing;
  } else if (!files.pts.empty()) {
    tryPart(v, [&] {
      const Points2 tracked = readPts(files.pts);
      Points3 snapped;
      for (const auto& p : tracked)
        if (auto s = v.snapPixel(p)) snapped.push_back(*s);
      if (snapped.size() == tracked.size()) {
        v.automaticLandmarks = std::move(snapped);
        v.landmarkSource = LandmarkSource::Tracker;
      }
    });
  }
  if (v.automaticContour.size() != static_cast<std::size_t>(kContourPoints))
    v.automaticContour.clear();
  if (v.result && static_cast<int>(v.result->mask.size()) == MaskTopology::standard().vertexCount())
    v.maskTriangles = MaskTopology::standard().triangles();
  v.applyReview({});
  findHoles(v);
  markHull(v);
  progress.report(1.0, "loaded");
  return v;
}

}  // namespace persona
