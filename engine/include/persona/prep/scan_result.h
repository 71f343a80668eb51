#pragma once
// What preprocessing produces for one scan, and the work folder that holds it.
//
// Frames:
//   image  – PNG pixels, x right, y down (as in .lm2 and .pts files);
//   scan   – the .bnt frame in mm, x right, y up, z towards the camera;
//   mask   – the standard control mask K0's frame (resources/masks/standard_mask.*).
// scan_from_image is the 2D similarity from (x, -y) of image pixels to scan x, y (the image
// y axis is flipped first, so the fitted transform itself never reflects).
//
// Work folder layout (written by `persona prep`, read by training and the studio):
//   WORK/summary.json                 accepted / rejected / failed / skipped scans
//   WORK/scans/<bsNNN>/<stem>.json    one ScanResult per scan (format "persona-prep", v1)
#include <filesystem>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "persona/core/landmarks.h"
#include "persona/geometry/procrustes.h"
#include "persona/scan/bosphorus.h"

namespace persona {

enum class ScanStatus { Accepted, Rejected };

// A problem found while preprocessing a scan. 'severe' flags reject the scan.
struct QualityFlag {
  std::string code;     // stable identifier, e.g. "registration_residual"
  std::string message;  // one line for people
  bool severe = false;
};

struct ScanResult {
  static constexpr int kFormatVersion = 1;

  ScanId id;
  std::string className;  // "LFAU_12"
  ScanStatus status = ScanStatus::Accepted;
  std::vector<QualityFlag> flags;

  // 2D→3D registration of the 22 hand landmarks (.lm2 → x, y of .lm3).
  Similarity2 scan_from_image;
  int registrationPoints = 0;
  double registrationRms = 0.0;       // mm
  double registrationResidual = 0.0;  // normalised ε² in [0, 1]

  Points2 landmarksImage;  // 68 iBUG points as tracked on the PNG (image frame)
  Points3 landmarks;       // 68 iBUG points on the surface (scan frame)
  Points3 contour;         // kContourPoints face-contour points, ray k at k·22.5° (scan frame)
  Point3 contourCentroid = Point3::Zero();

  // Control mask: vertex i < 68 is iBUG point i; the rest follow the derivation rules of
  // the standard mask (same order as resources/masks/standard_mask.json).
  Points3 mask;  // scan frame
  // Mask vertices (0..67 = landmarks) whose x, y fell off the grid or on an unfilled hole:
  // their z is that of the nearest measured cell, and the scan carries a flag (severe for
  // tracked points 0..67).
  std::vector<int> missingDepth;
  // Tracked points that no classifier component uses (PreprocessOptions::unusedPoints, the
  // jaw line) which lay outside the photo or off the scanned area: moved onto the face
  // contour (docs/method.md, "Points outside the photo"), and the scan only flagged.
  std::vector<int> contourFallback;
  Points3 maskRegistered;  // mask frame, after Procrustes on the six stable points
  Similarity3 mask_from_scan;
  double maskRms = 0.0;  // mm in the mask frame, over the six stable points

  // Hole filling inside the hull of the mask's 2D points.
  int holesInHull = 0;
  int holesFilled = 0;

  // Which manual corrections were applied (from a studio workspace), for provenance.
  std::vector<std::string> corrections;
};

// Manual corrections made in the studio, applied by preprocessing when it runs again.
struct ScanCorrection {
  std::map<int, Point2> landmarks;  // iBUG index → scan-frame x, y (mm); depth is looked up
  std::map<int, Point2> contour;    // contour index 0..kContourPoints-1 → scan-frame x, y (mm)
  std::optional<bool> accepted;     // a person's accept (true) or reject (false) decision
  std::string reason;               // the reason given with a rejection
};
using Corrections = std::map<std::string, ScanCorrection>;  // by scan stem

std::string_view toString(ScanStatus s);

}  // namespace persona
