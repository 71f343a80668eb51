#pragma once
// Face contour of a scan (thesis §4.1.3): depth band, binarise, Sobel, 3x3 dilation,
// centroid, 16 rays every 22.5°.
//
// The depth band. The thesis keeps z > z(nose tip) − 0.5 cm and z < z(outer brow) + 1 cm,
// with z a distance *from* the camera. In .bnt files +Z points *towards* the camera (the
// nose tip has the largest z), so the same band — "not in front of the nose tip, not far
// behind the outer brows" — reads here as
//     z < z_nosetip + 5 mm   and   z > z_outerbrow − 10 mm.
// That removes the neck, the skull behind the forehead and the ears, as in the thesis.
//
// Steps added for robustness, each because real scans need it:
//  * only the connected component of the band that holds the nose tip is kept (hair, a
//    shoulder or a stray blob can fall inside the band too);
//  * that component's inner holes (eyes, an open mouth, dropouts) are filled before the
//    edges are taken, so rays meet the *outer* contour only;
//  * along a ray the outermost run of edge pixels is taken and its middle is the contour
//    point (the dilated Sobel edge is a few cells wide and straddles the boundary).
#include <string>

#include "persona/core/landmarks.h"
#include "persona/scan/depth_map.h"

namespace persona {

// Points of a face contour (thesis: 16 rays, 22.5° apart): what preprocessing writes, what
// the studio shows and corrects, and what workspace contour edits index.
inline constexpr int kContourPoints = 16;

struct ContourOptions {
  double frontMargin = 5.0;   // mm in front of the nose tip still kept (thesis δ1)
  double backMargin = 10.0;   // mm behind the outer brows still kept (thesis δ2)
  int rays = kContourPoints;  // rays, evenly spaced
  int minComponentCells = 200;
  void check() const;  // InvalidArgument for impossible values
};

struct FaceContour {
  bool ok = false;
  std::string failure;  // why ok is false, one line
  Points3 points;       // ray k at angle k·360°/rays from +x, counter-clockwise (scan frame)
  Point3 centroid = Point3::Zero();  // of the edge pixels, scan frame (z by depth look-up)
  int faceCells = 0;                 // cells of the kept face region
};

// noseTip: scan-frame x, y, z of the nose tip; zOuterBrow: depth of the outer brows.
FaceContour estimateContour(const DepthMap& map, const Point3& noseTip, double zOuterBrow,
                            const ContourOptions& options = {});

}  // namespace persona
