#include "tiny_database.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include "persona/core/files.h"
#include "persona/core/image.h"
#include "persona/core/pts.h"
#include "persona/prep/work_folder.h"
#include "persona/scan/bosphorus.h"
#include "persona/scan/contour.h"

namespace tiny {

using persona::Point2;
using persona::Point3;

namespace {
constexpr double kHalfWidth = 80, kHalfHeight = 95;  // grid extent (mm)
constexpr double kA = 76, kB = 92;                   // face ellipse semi-axes

bool inHole(double x, double y) {
  const bool besideNose = x > -24 && x < -16 && y > -6 && y < 2;
  const bool openMouth = x > -10 && x < 10 && y > -41 && y < -35;
  const bool forehead = x > -8 && x < 8 && y > 72 && y < 80;
  return besideNose || openMouth || forehead;
}
}  // namespace

double surfaceZ(double x, double y, int subject) {
  const double s = 1.0 + 0.03 * (subject - 1);
  const double e = 1.0 - (x / (kA * s)) * (x / (kA * s)) - (y / (kB * s)) * (y / (kB * s));
  if (e <= 0.02) return std::numeric_limits<double>::quiet_NaN();
  const double nose = 14.0 * std::exp(-(x * x + (y - 8) * (y - 8) / 2.5) / (2 * 9.0 * 9.0));
  return 75.0 * (std::sqrt(e) - 1.0) + nose - 14.0;
}

std::vector<std::string> write(const std::filesystem::path& db, const std::filesystem::path& work,
                               const Options& o) {
  const int cols = static_cast<int>(std::round(2 * kHalfWidth / o.cell)) + 1;
  const int rows = static_cast<int>(std::round(2 * kHalfHeight / o.cell)) + 1;
  const int width = static_cast<int>(2 * kHalfWidth * o.pixelsPerMm);
  const int height = static_cast<int>(2 * kHalfHeight * o.pixelsPerMm);
  auto uOf = [](double x) { return (x + kHalfWidth) / (2 * kHalfWidth); };
  auto vOf = [](double y) { return (kHalfHeight - y) / (2 * kHalfHeight); };
  std::vector<std::string> stems;
  for (int subject = 1; subject <= o.subjects; ++subject) {
    for (const auto& code : o.codes) {
      char name[16];
      std::snprintf(name, sizeof name, "bs%03d", subject);
      const std::string stem = std::string(name) + "_" + code;
      const persona::ScanId id = persona::ScanId::parse(stem);
      const auto dir = db / name;
      persona::ensureDirectory(dir);
      const double smile =
          code.find("12") != std::string::npos || code.find("HAPPY") != std::string::npos ? 1.0
                                                                                          : 0.0;

      persona::BntGrid g;
      g.rows = rows;
      g.cols = cols;
      g.imageName = stem + ".png";
      for (auto* plane : {&g.x, &g.y, &g.z, &g.u, &g.v}) plane->resize(g.size());
      for (int r = 0; r < rows; ++r)
        for (int c = 0; c < cols; ++c) {
          const std::size_t i = g.index(r, c);
          const double x = -kHalfWidth + c * o.cell, y = kHalfHeight - r * o.cell;
          const double z = surfaceZ(x, y, subject);
          g.u[i] = uOf(x);
          g.v[i] = vOf(y);
          if (std::isnan(z) || inHole(x, y)) {
            g.x[i] = g.y[i] = g.z[i] = g.zmin;
          } else {
            g.x[i] = x;
            g.y[i] = y;
            g.z[i] = z;
          }
        }
      persona::writeBnt(dir / (stem + ".bnt"), g);

      // The photo: skin gradient, darker eyes and lips, a faint grid to see texture.
      persona::RgbImage img;
      img.width = width;
      img.height = height;
      img.rgb.resize(static_cast<std::size_t>(width) * height * 3);
      for (int py = 0; py < height; ++py)
        for (int px = 0; px < width; ++px) {
          const double x = px / o.pixelsPerMm - kHalfWidth, y = kHalfHeight - py / o.pixelsPerMm;
          auto* p = img.pixel(px, py);
          const double z = surfaceZ(x, y, subject);
          if (std::isnan(z)) {
            p[0] = 40, p[1] = 70, p[2] = 110;
            continue;
          }
          double r = 215 + 0.3 * y, gg = 165 + 0.2 * y, b = 140 - 0.2 * x;
          const bool eye = (std::hypot(std::abs(x) - 31, (y - 33) * 1.8) < 14);
          const bool lips = std::abs(x) < 25 - 8 * smile && std::abs(y + 38 - 2 * smile) < 8;
          if (eye) r *= 0.45, gg *= 0.45, b *= 0.6;
          if (lips) r *= 0.95, gg *= 0.45, b *= 0.5;
          if ((px / 16 + py / 16) % 2) r *= 0.93, gg *= 0.93, b *= 0.93;
          p[0] = static_cast<std::uint8_t>(std::clamp(r, 0.0, 255.0));
          p[1] = static_cast<std::uint8_t>(std::clamp(gg, 0.0, 255.0));
          p[2] = static_cast<std::uint8_t>(std::clamp(b, 0.0, 255.0));
        }
      persona::writePng(dir / (stem + ".png"), img, 1);

      // Landmarks on the surface; the smile widens the mouth.
      persona::Points2 xy = persona::ibug::meanFace();
      const double s = 1.0 + 0.03 * (subject - 1);
      for (int i = 0; i < persona::ibug::kCount; ++i) {
        xy[i] *= 0.97 * s;
        if (i >= 48 && smile > 0) xy[i].x() *= 1.12, xy[i].y() += 2.0 * std::abs(xy[i].x()) / 25.0;
      }
      auto onSurface = [&](const Point2& p) {
        // The nearest surface cell, as a reader of the grid would find it.
        const int c =
            std::clamp(static_cast<int>(std::round((p.x() + kHalfWidth) / o.cell)), 0, cols - 1);
        const int r =
            std::clamp(static_cast<int>(std::round((kHalfHeight - p.y()) / o.cell)), 0, rows - 1);
        const double x = -kHalfWidth + c * o.cell, y = kHalfHeight - r * o.cell;
        double z = surfaceZ(x, y, subject);
        if (std::isnan(z)) z = surfaceZ(0.9 * x, 0.9 * y, subject);
        return Point3(x, y, z);
      };
      auto pixel = [&](const Point3& p) { return Point2(uOf(p.x()) * width, vOf(p.y()) * height); };
      persona::Points3 lm3;
      persona::Points2 lm2px;
      for (const auto& p : xy) {
        lm3.push_back(onSurface(p));
        lm2px.push_back(pixel(lm3.back()));
      }
      persona::writePts(dir / (stem + ".pts"), lm2px);

      const int handFrom68[22] = {17, 19, 21, 22, 24, 26, 36, 39, 42, 45, -1,
                                  -2, 31, 30, 35, 48, 51, 54, 62, 66, 57, 8};
      persona::Bosphorus2 h2;
      persona::Lm3File h3;
      for (int k = 0; k < persona::bosphorus::kCount; ++k) {
        const Point3 p = handFrom68[k] >= 0 ? lm3[handFrom68[k]]
                                            : onSurface(Point2(handFrom68[k] == -1 ? -9 : 9, 24));
        h3.points[k] = p;
        h2[k] = pixel(p);
      }
      persona::writeFileAtomic(dir / (stem + ".lm2"), persona::formatLm2(h2));
      persona::writeFileAtomic(dir / (stem + ".lm3"), persona::formatLm3(h3));

      if (!work.empty() && subject <= o.preprocessedSubjects) {
        persona::ScanResult res;
        res.id = id;
        res.className = id.className();
        res.registrationPoints = 22;
        res.registrationResidual = 0.002 * subject + 0.001 * static_cast<double>(stems.size());
        res.registrationRms = 0.4;
        res.landmarks = lm3;
        res.landmarksImage = lm2px;
        Point3 centroid = Point3::Zero();
        for (const auto& p : lm3) centroid += p;
        centroid /= static_cast<double>(lm3.size());
        res.contourCentroid = centroid;
        for (int k = 0; k < persona::kContourPoints; ++k) {
          const double a = k * (360.0 / persona::kContourPoints) * M_PI / 180.0;
          res.contour.push_back(
              onSurface(Point2(centroid.x() + 0.9 * kA * s * std::cos(a) * 0.92,
                               centroid.y() + 0.9 * kB * s * std::sin(a) * 0.85)));
        }
        res.mask = lm3;
        // Derived vertices: cheeks and lower forehead.
        for (const auto& p : {Point2(-42, 5), Point2(42, 5), Point2(-30, -20), Point2(30, -20),
                              Point2(-25, 62), Point2(0, 60), Point2(25, 62)})
          res.mask.push_back(onSurface(p));
        res.maskRegistered = res.mask;
        persona::writeScanResult(persona::WorkFolder(work).scanFile(id), res);
      }
      stems.push_back(stem);
    }
  }
  std::sort(stems.begin(), stems.end());
  return stems;
}

}  // namespace tiny
