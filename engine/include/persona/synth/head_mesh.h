#pragma once
// The generator's parametric face as a closed triangle mesh at rest, for the default avatar
// (`persona avatar-make`, resources/avatars/README.md): the face surface on a regular grid
// with the lips cut apart between the mouth corners and the eye openings cut out, a back of
// the head stitched to its outline, two eyeballs and a dark mouth cavity.
#include <Eigen/Core>
#include <array>
#include <cstdint>
#include <vector>

#include "persona/core/landmarks.h"

namespace persona::synth {

struct HeadMeshOptions {
  int subject = -1;        // a generator subject (with seed); -1: the rig's mean proportions
  std::uint64_t seed = 1;  // the generator's seed
  double step = 1.5;       // grid step of the face surface (mm)
  void check() const;      // InvalidArgument naming the member
};

struct HeadMesh {
  Eigen::Matrix<double, Eigen::Dynamic, 3> vertices;  // mm, the scan frame (y up, z to the viewer)
  Eigen::Matrix<int, Eigen::Dynamic, 3> triangles;    // counter-clockwise seen from outside
  Eigen::Matrix<float, Eigen::Dynamic, 3> colours;    // per vertex, [0, 1]
  // Vertex ranges [first, first + count) of the parts that do not deform (eyeballs, cavity).
  std::vector<std::array<int, 2>> rigid;
  // The face's control mask at rest in this frame (standard mask vertex order): iBUG points
  // and derived vertices on the surface, as prep builds a scan's mask.
  Points3 mask;
};

HeadMesh parametricHead(const HeadMeshOptions& options = {});

}  // namespace persona::synth
