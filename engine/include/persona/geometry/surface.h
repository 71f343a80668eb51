#pragma once
// Closest points on a triangle mesh (the avatar binding fit projects the warped control mask
// onto an avatar's surface with it; README.md "Binding from picked points").
#include <Eigen/Core>
#include <limits>
#include <vector>

namespace persona {

// The point of triangle (a, b, c) closest to p (by the triangle's Voronoi regions: a vertex,
// an edge or the inside). A degenerate triangle gives the closest point of its edges.
Eigen::Vector3d closestPointOnTriangle(const Eigen::Vector3d& p, const Eigen::Vector3d& a,
                                       const Eigen::Vector3d& b, const Eigen::Vector3d& c);

// A triangle mesh searched for closest points: every triangle whose bounding box is nearer
// than the best point found so far is tested (brute force with a bounding test; the nearest
// vertex on a triangle gives the first bound). Fast enough for tens of thousands of
// triangles and a few hundred queries.
class TriangleSurface {
 public:
  using Vertices = Eigen::Matrix<double, Eigen::Dynamic, 3>;
  using Triangles = Eigen::Matrix<int, Eigen::Dynamic, 3>;
  // Triangles name rows of `vertices` (checked: InvalidArgument otherwise); no triangles: an
  // empty surface, on which closest() finds nothing.
  TriangleSurface(const Vertices& vertices, const Triangles& triangles);
  struct Hit {
    Eigen::Vector3d point = Eigen::Vector3d::Zero();
    int triangle = -1;  // -1: the surface is empty
    double distance = std::numeric_limits<double>::infinity();
  };
  Hit closest(const Eigen::Vector3d& p) const;
  // Where the line through p along `direction` (either way) meets the surface nearest p:
  // `distance` is that point's distance from p; triangle -1 when the line misses.
  Hit alongLine(const Eigen::Vector3d& p, const Eigen::Vector3d& direction) const;

 private:
  Vertices vertices_;
  Triangles triangles_;
  std::vector<int> onTriangle_;                     // vertices used by a triangle
  Eigen::Matrix<double, Eigen::Dynamic, 6> boxes_;  // per triangle: min xyz, max xyz
};

}  // namespace persona
