#pragma once
// An avatar: a triangle mesh (read through OpenMesh from OBJ, PLY, OFF or STL, through
// tinygltf from glTF 2.0) and its binding, which places the control mask's 95 vertices on it,
// and the deformer that carries a control mask's motion to every avatar vertex (docs/method.md,
// "Avatar deformation"; the binding file: docs/formats.md).
#include <Eigen/Core>
#include <array>
#include <filesystem>
#include <string>
#include <vector>

#include "persona/core/landmarks.h"
#include "persona/geometry/procrustes.h"

namespace persona::avatar {

using Vertices = Eigen::Matrix<double, Eigen::Dynamic, 3>;
using Triangles = Eigen::Matrix<int, Eigen::Dynamic, 3>;
using Colours = Eigen::Matrix<float, Eigen::Dynamic, 3>;  // RGB in [0, 1]

struct Avatar {
  std::string name;     // the file it was read from (for messages)
  Vertices vertices;    // avatar frame (any unit; the default avatar: mm, y up, z to the viewer)
  Triangles triangles;  // counter-clockwise seen from outside
  Colours colours;      // per vertex; empty when the file has none
  int vertexCount() const { return static_cast<int>(vertices.rows()); }
  double size() const;  // the bounding box diagonal
};

// FormatError naming the file: unreadable or not a mesh, a face that is not a triangle
// ("not a triangle mesh"), faces OpenMesh had to drop as non-manifold, no faces.
// .gltf and .glb files go to parseGltfAvatar().
Avatar loadAvatar(const std::filesystem::path& path);
// A glTF 2.0 file's bytes (binary when they start with "glTF", else text) as an avatar: the
// triangle primitives of its first mesh merged in order (no vertex welded), POSITION moved by
// the world transform of the first node that uses the mesh and turned from glTF's metres into
// millimetres, the colour COLOR_0 × the material's baseColorFactor (linear, stored as sRGB;
// none when no primitive has a colour or a material). External buffers are read from
// `folder` (empty: none are); a URI leading out of it is refused. FormatError naming the file
// and the part at fault: no mesh, a primitive that is not TRIANGLES, no POSITION, an accessor
// or view out of its buffer's range, an index naming a missing vertex, a missing buffer file.
Avatar parseGltfAvatar(const std::string& bytes, const std::string& fileNameForErrors,
                       const std::filesystem::path& folder = {});
// Binary PLY with vertex colours (when present), written atomically.
void saveAvatar(const std::filesystem::path& path, const Avatar& avatar);

// Where the control mask's vertices sit on the avatar.
struct Binding {
  static constexpr int kFormatVersion = 1;
  struct Control {
    int vertex = -1;                                     // an avatar vertex, or -1 ...
    Eigen::Vector3d position = Eigen::Vector3d::Zero();  // ... a position in the avatar frame
  };
  std::string mesh;               // the mesh file it was made for (information)
  int meshVertexCount = 0;        // its vertex count (checked against the avatar)
  Similarity3 avatarFromMask;     // maps K0 (mask frame) coordinates into the avatar frame
  std::vector<Control> controls;  // one per standard-mask vertex, in its order
  // Vertex ranges [first, first + count) that move with no control (eyeballs, mouth cavity).
  std::vector<std::array<int, 2>> rigid;
  EIGEN_MAKE_ALIGNED_OPERATOR_NEW
};

std::string serializeBinding(const Binding& b);
// FormatError naming the file and field; VersionError for a newer file.
Binding parseBinding(const std::string& text, const std::string& fileNameForErrors);
Binding readBinding(const std::filesystem::path& path);
void writeBinding(const std::filesystem::path& path, const Binding& b);  // atomic
// FormatError naming the binding file and field unless the binding fits the avatar: the
// vertex count it was made for, every control vertex and rigid range inside the mesh, and
// the mesh manifold at every bound vertex (each edge of the triangles around it in at most
// two triangles, one fan of triangles).
void checkBinding(const Avatar& avatar, const Binding& b, const std::string& bindingFile);
// The control positions in the avatar frame, in the standard mask's order.
Points3 controlPositions(const Avatar& avatar, const Binding& b);

// A control mask from a JSON file: a list of the standard mask's 95 [x, y, z] (K0's frame),
// or an object whose "mask" is such a list (a truth file's frame, a keyframe component).
Points3 readControlMask(const std::filesystem::path& path);

// Points picked on a new mesh for `avatar-bind`: iBUG index → position in the avatar frame.
// Must hold at least the six stable points, the mouth corners 48, 54 and the outer eye
// corners 36, 45. File: {"format": "persona-avatar-points", "version": 1,
// "points": {"39": [x, y, z], ...}} (docs/formats.md).
struct PickedPoints {
  std::string file;  // for messages
  std::vector<int> ibug;
  Points3 positions;
};
PickedPoints readPickedPoints(const std::filesystem::path& path);
// The iBUG indices a picked-points file must hold.
const std::vector<int>& requiredPickedPoints();
// A binding from picked points (README.md, "Binding from picked points"): the least-squares
// similarity S (with scale) from those K0 vertices onto the picked points is the binding's
// avatar_from_mask; K0 mapped by S is warped by radial basis functions r with a linear
// polynomial, exact at the picked points, so that every picked K0 vertex lands on its picked
// position; every other warped control is moved onto the mesh surface — along the mask's
// depth axis where the surface faces it, else to the closest point — and bound there (a
// position), the picked ones at their picked positions. DataError naming the
// picks file when the picks do not fix a warp (coincident picks, all in one plane).
struct BindFit {
  Binding binding;
  // Avatar-frame units. The similarity's residual at the picked points (how far the new face's
  // proportions are from K0's), its largest at pick `similarityMaxPoint` (iBUG index).
  double similarityRms = 0.0, similarityMax = 0.0;
  int similarityMaxPoint = -1;
  double warpMax = 0.0;  // the warp's largest miss of a picked point (0 up to rounding)
  // The warped controls' distance to the surface point they were bound to (not the picked),
  // and how many were moved along the mask's depth axis (the others to the closest point).
  double projectionMean = 0.0, projectionMax = 0.0;
  int projectionMaxControl = -1;  // standard-mask vertex index
  int alongDepth = 0;
  // The picked points' own distance from the surface (they are bound where they were picked).
  double pickedOffSurfaceMax = 0.0;
  int pickedOffSurfaceMaxPoint = -1;
  EIGEN_MAKE_ALIGNED_OPERATOR_NEW
};
BindFit bindFromPicks(const Avatar& avatar, const PickedPoints& picks, const std::string& meshName);

// Carries a control mask's motion to the avatar (radial basis functions r with a linear
// polynomial, solved once; see docs/method.md). Separate interpolants for the two sides of
// the lips and of each eye's lids keep them from crossing; a falloff with the distance to
// the nearest control keeps the back of the head still.
class Deformer {
 public:
  Deformer(const Avatar& avatar, const Binding& binding);
  // mask95: a control mask in K0's frame (standard mask vertex order). Returns the deformed
  // avatar vertices; the standard mask K0 itself gives the rest mesh. InvalidArgument for a
  // mask of another vertex count.
  Vertices deform(const Points3& mask95) const;
  void deformInto(const Points3& mask95, Vertices& out) const;
  // Per vertex: how much it follows the controls (0: never moves), for tests and display.
  const std::vector<float>& influence() const { return influence_; }

 private:
  Vertices rest_;
  Similarity3 avatarFromMask_;
  Points3 k0_;
  std::vector<int> moving_;  // vertices with a non-zero row
  Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor> weights_;  // moving × 95
  std::vector<float> influence_;
};

// Pairs of triangles among `subset` (indices into avatar triangles) that intersect, not
// counting pairs that share a vertex. Brute force with bounding-box rejection.
int countTriangleIntersections(const Vertices& vertices, const Triangles& triangles,
                               const std::vector<int>& subset);

}  // namespace persona::avatar
