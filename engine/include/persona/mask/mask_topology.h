#pragma once
// The control mask (thesis §4.1.4, re-derived for iBUG 68): vertices, their labels and
// derivation rules, triangles, and the standard mask K0.
//
// Vertex i < 68 is iBUG point i. Every further vertex is *derived* from the 68 points by a
// rule that uses 2D positions only (so the same rule works on video), written as one affine
// combination of iBUG points per coordinate: x = Σ wx_k · x_k, y = Σ wy_k · y_k with
// Σ wx_k = Σ wy_k = 1 (midpoints, reflections 2a − b, "x of one point, y of another", as in
// the thesis's Table 4.1). Per-coordinate rules are invariant to translation and to scaling
// or flipping either axis, so they give the same vertices on image pixels (y down) and on
// scan millimetres (y up); they assume an upright face (no strong roll).
//
// Files: a mesh (OBJ, OFF or PLY, read and written with OpenMesh) holding K0's vertex
// positions and the triangles, and a JSON sidecar (format "persona-mask", version 1) with one
// entry per vertex: name, MPEG-4 feature point (or ""), source ("ibug" index or "rule").
// The standard mask ships as resources/masks/standard_mask.obj + standard_mask.json and is
// produced by `persona mask-standard` (see resources/masks/README.md).
#include <array>
#include <filesystem>
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "persona/core/landmarks.h"

namespace persona {

struct MaskTerm {
  int ibug = 0;       // iBUG index 0..67
  double weight = 0;  // weights of one coordinate sum to 1
};

struct MaskVertex {
  std::string name;            // "jaw_3", "glabella", "forehead_left_outer"
  std::string mpeg4;           // MPEG-4 feature point ("2.1"), or "" when none
  int ibug = -1;               // the iBUG index for tracked vertices, -1 for derived ones
  std::string rule;            // derived: the rule in words ("midpoint of 21 and 22")
  std::vector<MaskTerm> x, y;  // derived: the affine combinations
  bool derived() const { return ibug < 0; }
};

using Triangle = std::array<int, 3>;

class MaskTopology {
 public:
  // The six stable points of the thesis's K0 registration, as iBUG indices: inner eye corners
  // 39 and 42, nose tip 30, nostrils 31 and 35, upper-lip middle 51. The one list: scans are
  // registered to K0 on them (preprocessing, in 3D) and frames to a model's reference
  // (classification, in 2D; docs/architecture.md, "One registration convention"). See
  // mask_from_scan in persona/prep/preprocessor.h for why these six.
  static constexpr std::array<int, 6> kStablePoints = {39, 42, 30, 31, 35, 51};

  MaskTopology() = default;
  MaskTopology(std::vector<MaskVertex> vertices, std::vector<Triangle> triangles, Points3 neutral);

  // The standard mask compiled in from resources/masks/.
  static const MaskTopology& standard();
  // A mask from a mesh file and its sidecar; FormatError naming the file and field.
  static MaskTopology load(const std::filesystem::path& mesh, const std::filesystem::path& labels);
  // From in-memory texts; meshExtension is "obj", "off" or "ply".
  static MaskTopology parse(const std::string& meshText, const std::string& meshExtension,
                            const std::string& labelsJson, const std::string& meshName,
                            const std::string& labelsName);
  // Writes both files atomically. The sidecar names the mesh file by its file name.
  void save(const std::filesystem::path& mesh, const std::filesystem::path& labels) const;

  int vertexCount() const { return static_cast<int>(vertices_.size()); }
  const std::vector<MaskVertex>& vertices() const { return vertices_; }
  const std::vector<Triangle>& triangles() const { return triangles_; }
  const Points3& neutral() const { return neutral_; }  // K0, mask frame (mm)
  int indexOf(const std::string& name) const;          // -1 when absent

  // All vertices' x, y from the 68 iBUG points (any frame; see the header comment).
  Points2 derive2D(const Points2& ibug68) const;
  // 3D vertices: x, y as given (one per vertex), z from 'depth'; a vertex without depth gets
  // NaN z and its index is appended to 'missing'.
  Points3 build3D(const Points2& xy,
                  const std::function<std::optional<double>(const Point2&)>& depth,
                  std::vector<int>* missing = nullptr) const;

 private:
  void validate(const std::string& where) const;
  std::vector<MaskVertex> vertices_;
  std::vector<Triangle> triangles_;
  Points3 neutral_;
};

// The derivation rules of the standard mask: vertices 68.. in order (design table, in the
// spirit of the thesis's Table 4.1). Vertices 0..67 are the iBUG points.
std::vector<MaskVertex> standardMaskVertices();

// Builds the standard mask K0 from a mean face given as the 68 iBUG points in 3D (scan frame:
// x right, y up, z towards the camera). Derived vertices take their x, y from the rules and
// their z from a smooth fit of the 68 depths (quadratic surface plus a regularised thin-plate
// spline of the residuals). Triangles: Delaunay triangulation of the 2D vertices with the
// mouth and eye openings held open, minus the triangles inside an opening or bridging it
// and minus thin triangles on the outer border.
MaskTopology buildStandardMask(const Points3& meanFace);

}  // namespace persona
