#include "persona/geometry/surface.h"

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>

#include "persona/core/error.h"

namespace persona {

Eigen::Vector3d closestPointOnTriangle(const Eigen::Vector3d& p, const Eigen::Vector3d& a,
                                       const Eigen::Vector3d& b, const Eigen::Vector3d& c) {
  // Ericson, Real-Time Collision Detection, §5.1.5.
  const Eigen::Vector3d ab = b - a, ac = c - a, ap = p - a;
  const double d1 = ab.dot(ap), d2 = ac.dot(ap);
  if (d1 <= 0 && d2 <= 0) return a;
  const Eigen::Vector3d bp = p - b;
  const double d3 = ab.dot(bp), d4 = ac.dot(bp);
  if (d3 >= 0 && d4 <= d3) return b;
  const double vc = d1 * d4 - d3 * d2;
  if (vc <= 0 && d1 >= 0 && d3 <= 0) {
    const double den = d1 - d3;
    return den > 0 ? Eigen::Vector3d(a + (d1 / den) * ab) : a;
  }
  const Eigen::Vector3d cp = p - c;
  const double d5 = ab.dot(cp), d6 = ac.dot(cp);
  if (d6 >= 0 && d5 <= d6) return c;
  const double vb = d5 * d2 - d1 * d6;
  if (vb <= 0 && d2 >= 0 && d6 <= 0) {
    const double den = d2 - d6;
    return den > 0 ? Eigen::Vector3d(a + (d2 / den) * ac) : a;
  }
  const double va = d3 * d6 - d5 * d4;
  if (va <= 0 && (d4 - d3) >= 0 && (d5 - d6) >= 0) {
    const double den = (d4 - d3) + (d5 - d6);
    return den > 0 ? Eigen::Vector3d(b + ((d4 - d3) / den) * (c - b)) : b;
  }
  const double sum = va + vb + vc;
  if (!(sum > 0)) {
    // Degenerate (collinear or coincident corners): the closest point of the three edges.
    auto onSegment = [&](const Eigen::Vector3d& u, const Eigen::Vector3d& w) {
      const Eigen::Vector3d e = w - u;
      const double len2 = e.squaredNorm();
      const double t = len2 > 0 ? std::clamp((p - u).dot(e) / len2, 0.0, 1.0) : 0.0;
      return Eigen::Vector3d(u + t * e);
    };
    Eigen::Vector3d best = onSegment(a, b);
    for (const Eigen::Vector3d& q : {onSegment(b, c), onSegment(c, a)})
      if ((q - p).squaredNorm() < (best - p).squaredNorm()) best = q;
    return best;
  }
  const double v = vb / sum, w = vc / sum;
  return a + v * ab + w * ac;
}

TriangleSurface::TriangleSurface(const Vertices& vertices, const Triangles& triangles)
    : vertices_(vertices), triangles_(triangles) {
  const Eigen::Index nv = vertices.rows();
  std::vector<char> used(static_cast<std::size_t>(nv), 0);
  boxes_.resize(triangles.rows(), 6);
  for (Eigen::Index t = 0; t < triangles.rows(); ++t) {
    for (int k = 0; k < 3; ++k) {
      const int v = triangles(t, k);
      if (v < 0 || v >= nv)
        throw InvalidArgument("triangle " + std::to_string(t) + " names vertex " +
                              std::to_string(v) + " of " + std::to_string(nv));
      used[static_cast<std::size_t>(v)] = 1;
    }
    const Eigen::Vector3d a = vertices.row(triangles(t, 0)).transpose(),
                          b = vertices.row(triangles(t, 1)).transpose(),
                          c = vertices.row(triangles(t, 2)).transpose();
    boxes_.block<1, 3>(t, 0) = a.cwiseMin(b).cwiseMin(c).transpose();
    boxes_.block<1, 3>(t, 3) = a.cwiseMax(b).cwiseMax(c).transpose();
  }
  for (Eigen::Index v = 0; v < nv; ++v)
    if (used[static_cast<std::size_t>(v)]) onTriangle_.push_back(static_cast<int>(v));
}

TriangleSurface::Hit TriangleSurface::closest(const Eigen::Vector3d& p) const {
  Hit hit;
  if (triangles_.rows() == 0) return hit;
  // The nearest vertex on a triangle bounds the distance from above.
  double best = std::numeric_limits<double>::infinity();
  for (int v : onTriangle_) best = std::min(best, (vertices_.row(v).transpose() - p).squaredNorm());
  best *= 1.0 + 1e-12;
  for (Eigen::Index t = 0; t < triangles_.rows(); ++t) {
    const Eigen::Vector3d lo = boxes_.block<1, 3>(t, 0).transpose(),
                          hi = boxes_.block<1, 3>(t, 3).transpose();
    const double box = (lo - p).cwiseMax(p - hi).cwiseMax(0.0).squaredNorm();
    if (box > best) continue;
    const Eigen::Vector3d q = closestPointOnTriangle(p, vertices_.row(triangles_(t, 0)).transpose(),
                                                     vertices_.row(triangles_(t, 1)).transpose(),
                                                     vertices_.row(triangles_(t, 2)).transpose());
    const double d = (q - p).squaredNorm();
    if (d <= best) {  // true for a triangle of the nearest vertex at least
      best = d;
      hit.point = q;
      hit.triangle = static_cast<int>(t);
    }
  }
  hit.distance = (hit.point - p).norm();
  return hit;
}

TriangleSurface::Hit TriangleSurface::alongLine(const Eigen::Vector3d& p,
                                                const Eigen::Vector3d& direction) const {
  Hit hit;
  const double len = direction.norm();
  if (!(len > 0)) return hit;
  const Eigen::Vector3d d = direction / len;
  for (Eigen::Index t = 0; t < triangles_.rows(); ++t) {
    // The line's parameter range inside the triangle's box (slabs); skip boxes it misses or
    // that lie farther than the best hit.
    double lo = -std::numeric_limits<double>::infinity(), hi = -lo;
    bool miss = false;
    for (int k = 0; k < 3 && !miss; ++k) {
      const double b0 = boxes_(t, k), b1 = boxes_(t, 3 + k);
      if (std::abs(d[k]) < 1e-15) {
        miss = p[k] < b0 || p[k] > b1;
        continue;
      }
      double t0 = (b0 - p[k]) / d[k], t1 = (b1 - p[k]) / d[k];
      if (t0 > t1) std::swap(t0, t1);
      lo = std::max(lo, t0);
      hi = std::min(hi, t1);
      miss = lo > hi;
    }
    if (miss || (lo * hi > 0 && std::min(std::abs(lo), std::abs(hi)) > hit.distance)) continue;
    // Möller–Trumbore on the whole line.
    const Eigen::Vector3d a = vertices_.row(triangles_(t, 0)).transpose(),
                          e1 = vertices_.row(triangles_(t, 1)).transpose() - a,
                          e2 = vertices_.row(triangles_(t, 2)).transpose() - a;
    const Eigen::Vector3d h = d.cross(e2);
    const double det = e1.dot(h);
    if (std::abs(det) < 1e-14 * e1.norm() * e2.norm()) continue;
    const Eigen::Vector3d s = p - a;
    const double u = s.dot(h) / det;
    if (u < 0.0 || u > 1.0) continue;
    const Eigen::Vector3d q = s.cross(e1);
    const double v = d.dot(q) / det;
    if (v < 0.0 || u + v > 1.0) continue;
    const double at = e2.dot(q) / det;
    if (std::abs(at) < hit.distance) {
      hit.distance = std::abs(at);
      hit.point = a + u * e1 + v * e2;
      hit.triangle = static_cast<int>(t);
    }
  }
  return hit;
}

}  // namespace persona
