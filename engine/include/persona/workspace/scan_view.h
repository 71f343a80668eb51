#pragma once
// Everything a reviewer looks at for one scan, gathered from the database files, the work
// folder and the workspace's corrections: the surface (valid grid cells with their photo
// colours), interior holes, the 22 hand landmarks, the 68 landmarks, the kContourPoints
// contour points and the control mask, plus look-ups between photo pixels and the surface.
//
// Frames as in persona/prep/scan_result.h (image pixels; scan mm). A point "snaps to the
// surface" by taking the nearest valid grid cell: in the photo by the cells' (U·w, V·h)
// pixels, in the scan by the cells' x, y.
#include <array>
#include <cstdint>
#include <filesystem>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "persona/core/image.h"
#include "persona/core/landmarks.h"
#include "persona/core/progress.h"
#include "persona/prep/scan_result.h"
#include "persona/scan/bosphorus.h"
#include "persona/scan/contour.h"
#include "persona/workspace/workspace.h"

namespace persona {

// Where the automatic landmarks come from.
enum class LandmarkSource { None, Preprocessing, Tracker };

class ScanView {
 public:
  ScanFiles files;
  BntGrid grid;
  RgbImage image;                    // empty when the scan has no photo
  std::vector<std::uint32_t> valid;  // grid indices of surface cells
  std::vector<std::uint8_t> colors;  // RGB per valid cell (grey when there is no photo)
  std::vector<std::uint32_t> holes;  // background cells enclosed by the surface
  Points3 holePositions;             // each hole interpolated from its row and column
  std::vector<bool> holeInHull;      // inside the hull of the mask (filled by preprocessing)
  Bosphorus2 hand2;                  // .lm2 (image pixels)
  Bosphorus3 hand3;                  // .lm3 (scan frame)
  std::optional<ScanResult> result;  // from the work folder, when preprocessed
  LandmarkSource landmarkSource = LandmarkSource::None;
  std::vector<std::string> warnings;  // one line each, naming the file (unreadable parts)

  Points3 automaticLandmarks;  // 68 or empty
  Points3 automaticContour;    // kContourPoints or empty
  // After applyReview(): automatic values overridden by the workspace's corrections.
  Points3 landmarks;
  Points3 contour;
  std::vector<bool> landmarkCorrected;
  std::vector<bool> contourCorrected;
  Points3 mask;  // control mask vertices (scan frame); vertices < 68 follow the landmarks,
                 // derived vertices whose rule uses a corrected landmark are re-derived
  // The mask's triangles when the result's mask has the standard topology, else empty.
  std::vector<std::array<int, 3>> maskTriangles;

  // Replaces the effective points with the automatic ones overridden by 'review'.
  void applyReview(const ScanReview& review);

  Point3 cellPoint(std::size_t cell) const;
  Point2 cellPixel(std::size_t cell) const;
  // Nearest surface cell (grid index); nullopt when the scan has no valid cell.
  std::optional<std::size_t> nearestToPixel(const Point2& pixel) const;
  std::optional<std::size_t> nearestToXY(const Point2& xy) const;
  // A scan-frame point shown on the photo (through the nearest surface cell).
  Point2 pixelOf(const Point3& p) const;
  // The surface point under a photo pixel.
  std::optional<Point3> snapPixel(const Point2& pixel) const;
  // Depth range of the surface (for colouring by depth).
  double zLow = 0.0, zHigh = 1.0;

  struct Index;
  std::shared_ptr<const Index> index;  // kd-trees over valid cells

 private:
  void rederiveMask();
};

// Loads one scan. The work folder may be empty. Throws IoError/FormatError naming the file
// for an unreadable .bnt; a missing photo or landmark file leaves that part empty.
ScanView loadScanView(const ScanFiles& files, const std::filesystem::path& workFolder,
                      const Progress& progress = {});

}  // namespace persona
