#pragma once
// A scan made in the tests from an analytic surface: a dome with a nose, sampled on a
// 0.8 mm grid, the standard mask's mean face (x, y) put on it as the 68 iBUG points, a
// 480x600 image that sees it through a known similarity, and the Bosphorus .lm2/.lm3 files.
// Used where the real synthetic generator is not needed (or not yet available).
#include <cmath>
#include <filesystem>
#include <numbers>

#include "persona/core/files.h"
#include "persona/core/image.h"
#include "persona/core/pts.h"
#include "persona/core/random.h"
#include "persona/geometry/procrustes.h"
#include "persona/mask/mask_topology.h"
#include "persona/scan/bosphorus.h"

namespace analytic {

using namespace persona;

inline constexpr double kDomeRadius = 110.0;
inline double domeZ(double x, double y) {
  const double r2 = x * x + 0.64 * y * y;
  return std::sqrt(std::max(0.0, kDomeRadius * kDomeRadius - r2)) - kDomeRadius;
}
inline double surfaceZ(double x, double y) {
  return domeZ(x, y) + 10.0 * std::exp(-(x * x / (2 * 49.0) + (y - 5) * (y - 5) / (2 * 196.0)));
}
// The measured region of the scanner: an ellipse, background outside.
inline bool onFace(double x, double y) {
  return x * x / (85.0 * 85.0) + y * y / (105.0 * 105.0) < 1.0;
}

struct Face {
  BntGrid grid;
  Points3 ibug3;   // 68 points on the surface, scan frame
  Points2 ibugPx;  // the same seen in the image
  Bosphorus2 lm2;
  Bosphorus3 lm3;
  int width = 480, height = 600;
  Similarity2 imageFromScan;  // pixel = imageFromScan(x, y) then y -> -y ... see pixel()
  Point2 pixel(const Point2& xy) const {
    const Point2 q = imageFromScan.apply(xy);  // (px, -py)
    return Point2(q.x(), -q.y());
  }
};

struct Options {
  double rollDegrees = 3.0;
  double pxPerMm = 2.4;
  bool holes = true;  // a disc hole inside the mask hull, one outside, dropouts
  std::uint64_t seed = 7;
};

// iBUG index standing in for each Bosphorus landmark (file order of docs/formats.md).
inline constexpr int kBosphorusFromIbug[22] = {17, 19, 21, 22, 24, 26, 36, 39, 42, 45, 27,
                                               28, 31, 30, 35, 48, 51, 54, 62, 66, 57, 8};

inline Face makeFace(const Options& o = {}) {
  Face f;
  const double step = 0.8, x0 = -95.0, y0 = 115.0;
  f.grid.cols = 238;
  f.grid.rows = 288;
  f.grid.zmin = -1e9;
  f.grid.imageName = "face.png";
  const std::size_t n = f.grid.size();
  for (auto* p : {&f.grid.x, &f.grid.y, &f.grid.z, &f.grid.u, &f.grid.v}) p->assign(n, 0.0);
  // image (px, -py) = s R (x, y) + t
  const double a = o.rollDegrees * std::numbers::pi / 180.0;
  f.imageFromScan.scale = o.pxPerMm;
  f.imageFromScan.rotation << std::cos(a), -std::sin(a), std::sin(a), std::cos(a);
  f.imageFromScan.translation = Point2(f.width / 2.0, -f.height / 2.0);
  Rng rng(o.seed);
  for (int r = 0; r < f.grid.rows; ++r)
    for (int c = 0; c < f.grid.cols; ++c) {
      const std::size_t i = f.grid.index(r, c);
      const double x = x0 + c * step, y = y0 - r * step;
      const Point2 px = f.pixel(Point2(x, y));
      f.grid.u[i] = px.x() / f.width;
      f.grid.v[i] = px.y() / f.height;
      bool hole = !onFace(x, y);
      if (o.holes) {
        hole = hole || std::hypot(x - 22, y + 12) < 5.0;  // inside the hull: a cheek dropout
        hole = hole || std::hypot(x, y - 88) < 4.0;       // above the forehead row: outside
        hole = hole || uniform01(rng) < 0.01;             // scattered dropouts
      }
      if (hole) {
        f.grid.x[i] = f.grid.y[i] = f.grid.z[i] = f.grid.zmin;
      } else {
        f.grid.x[i] = x;
        f.grid.y[i] = y;
        f.grid.z[i] = surfaceZ(x, y);
      }
    }
  const Points3& k0 = MaskTopology::standard().neutral();
  for (int i = 0; i < ibug::kCount; ++i) {
    const Point2 xy = k0[i].head<2>();
    f.ibug3.emplace_back(xy.x(), xy.y(), surfaceZ(xy.x(), xy.y()));
    f.ibugPx.push_back(f.pixel(xy));
  }
  for (int b = 0; b < bosphorus::kCount; ++b) {
    const int k = kBosphorusFromIbug[b];
    f.lm3[b] = f.ibug3[k];
    f.lm2[b] = f.ibugPx[k];
  }
  return f;
}

inline RgbImage grayImage(int w, int h) {
  RgbImage img;
  img.width = w;
  img.height = h;
  img.rgb.assign(static_cast<std::size_t>(w) * h * 3, 128);
  return img;
}

// Writes DIR/bsNNN/<stem>.{bnt,lm2,lm3,png,pts}; returns the path stem.
inline std::filesystem::path writeScan(const std::filesystem::path& dir, const ScanId& id,
                                       const Face& f) {
  const auto stem = scanPathStem(dir, id);
  ensureDirectory(stem.parent_path());
  auto with = [&](const char* ext) { return std::filesystem::path(stem.string() + ext); };
  BntGrid g = f.grid;
  g.imageName = id.stem() + ".png";
  writeBnt(with(".bnt"), g);
  writeFileAtomic(with(".lm2"), formatLm2(f.lm2));
  Lm3File lm3;
  lm3.points = f.lm3;
  writeFileAtomic(with(".lm3"), formatLm3(lm3));
  writePng(with(".png"), grayImage(f.width, f.height), 1);
  writePts(with(".pts"), f.ibugPx);
  return stem;
}

}  // namespace analytic
