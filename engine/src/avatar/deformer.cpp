// The avatar deformer (docs/method.md, "Avatar deformation").
#include <Eigen/Dense>
#include <algorithm>
#include <cmath>

#include "avatar/rbf.h"
#include "persona/avatar/avatar.h"
#include "persona/core/error.h"
#include "persona/mask/mask_topology.h"

namespace persona::avatar {

using rbf::rbfRow;
using rbf::RbfSystem;
using rbf::solveRbf;

namespace {
double smoothstep(double e0, double e1, double x) {
  const double t = std::clamp((x - e0) / (e1 - e0), 0.0, 1.0);
  return t * t * (3.0 - 2.0 * t);
}

// A pair of lips or lids that must not cross: between its corners, vertices below the seam
// follow an interpolant that ignores the upper side's controls and vice versa.
struct Zone {
  std::vector<int> upper, lower;      // controls of each side (iBUG indices)
  std::vector<Eigen::Vector2d> seam;  // polyline through the corners and the middle, by x
  double ramp = 0.0;                  // horizontal ramp beyond the corners (K0 mm)
  double bottom = -1e9, top = 1e9, vramp = 1.0;  // vertical band (K0 y)
  double weight(const Eigen::Vector3d& p) const {
    const double x0 = seam.front().x(), x1 = seam.back().x();
    const double bx = p.x() < x0 ? 1.0 - smoothstep(0.0, ramp, x0 - p.x())
                                 : (p.x() > x1 ? 1.0 - smoothstep(0.0, ramp, p.x() - x1) : 1.0);
    const double by = smoothstep(bottom - vramp, bottom + vramp, p.y()) *
                      (1.0 - smoothstep(top - vramp, top + vramp, p.y()));
    return bx * by;
  }
  bool below(const Eigen::Vector3d& p) const {
    if (p.x() <= seam.front().x()) return p.y() < seam.front().y();
    for (std::size_t i = 0; i + 1 < seam.size(); ++i)
      if (p.x() <= seam[i + 1].x()) {
        const double t = (p.x() - seam[i].x()) / (seam[i + 1].x() - seam[i].x());
        return p.y() < seam[i].y() + t * (seam[i + 1].y() - seam[i].y());
      }
    return p.y() < seam.back().y();
  }
};

Zone makeZone(const Points3& k, int cornerA, int cornerB, std::vector<int> upper,
              std::vector<int> lower, std::vector<std::pair<int, int>> middle, double ramp) {
  Zone z;
  z.upper = std::move(upper);
  z.lower = std::move(lower);
  z.ramp = ramp;
  z.seam.push_back(k[cornerA].head<2>());
  for (auto [u, l] : middle) z.seam.push_back(0.5 * (k[u] + k[l]).head<2>());
  z.seam.push_back(k[cornerB].head<2>());
  std::sort(z.seam.begin(), z.seam.end(),
            [](const Eigen::Vector2d& a, const Eigen::Vector2d& b) { return a.x() < b.x(); });
  return z;
}

}  // namespace

Deformer::Deformer(const Avatar& a, const Binding& b)
    : rest_(a.vertices),
      avatarFromMask_(b.avatarFromMask),
      k0_(MaskTopology::standard().neutral()) {
  const int nc = static_cast<int>(k0_.size());
  if (static_cast<int>(b.controls.size()) != nc)
    throw InvalidArgument("binding has " + std::to_string(b.controls.size()) +
                          " controls, the standard mask " + std::to_string(nc));
  const Points3 c = controlPositions(a, b);
  const Similarity3 maskFromAvatar = avatarFromMask_.inverse();
  Points3 ck;  // controls in K0's frame, for the zones
  for (const auto& p : c) ck.push_back(maskFromAvatar.apply(p));
  const double eyes = (c[36] - c[45]).norm();
  const double r0 = 0.15 * eyes, r1 = 0.55 * eyes, lambda = 0.01 * eyes;

  std::vector<Zone> zones;
  zones.push_back(makeZone(ck, 48, 54, {49, 50, 51, 52, 53, 61, 62, 63},
                           {55, 56, 57, 58, 59, 65, 66, 67},
                           {ibug::kInnerLipPairs.begin(), ibug::kInnerLipPairs.end()}, 8.0));
  zones.back().top = ck[33].y();
  zones.back().vramp = 3.0;
  zones.push_back(makeZone(ck, 36, 39, {37, 38}, {40, 41}, {{37, 41}, {38, 40}}, 3.0));
  zones.push_back(makeZone(ck, 42, 45, {43, 44}, {46, 47}, {{43, 47}, {44, 46}}, 3.0));
  for (std::size_t z = 1; z < zones.size(); ++z) {
    zones[z].bottom = ck[29].y();
    zones[z].top = 0.5 * (ck[19].y() + ck[24].y());
    zones[z].vramp = 2.0;
  }
  std::vector<int> all(static_cast<std::size_t>(nc));
  for (int i = 0; i < nc; ++i) all[static_cast<std::size_t>(i)] = i;
  const RbfSystem full = solveRbf(c, all, lambda);
  std::vector<std::array<RbfSystem, 2>> sides;  // per zone: [0] upper side, [1] lower side
  for (const Zone& z : zones) {
    auto without = [&](const std::vector<int>& drop) {
      std::vector<int> keep;
      for (int i : all)
        if (std::find(drop.begin(), drop.end(), i) == drop.end()) keep.push_back(i);
      return solveRbf(c, keep, lambda);
    };
    sides.push_back({without(z.lower), without(z.upper)});
  }

  std::vector<char> rigid(static_cast<std::size_t>(a.vertexCount()), 0);
  for (const auto& r : b.rigid) std::fill_n(rigid.begin() + r[0], r[1], 1);
  influence_.assign(static_cast<std::size_t>(a.vertexCount()), 0.0f);
  std::vector<Eigen::RowVectorXd> rows;
  for (int v = 0; v < a.vertexCount(); ++v) {
    if (rigid[static_cast<std::size_t>(v)]) continue;
    const Eigen::Vector3d p = rest_.row(v).transpose();
    double nearest = 1e300;
    for (const auto& q : c) nearest = std::min(nearest, (p - q).norm());
    const double f = 1.0 - smoothstep(r0, r1, nearest);
    if (f <= 0.0) continue;
    Eigen::RowVectorXd row = rbfRow(full, c, p, nc);
    const Eigen::Vector3d pk = maskFromAvatar.apply(p);
    for (std::size_t z = 0; z < zones.size(); ++z) {
      const double beta = zones[z].weight(pk);
      if (beta <= 0.0) continue;
      const RbfSystem& side = sides[z][zones[z].below(pk) ? 1 : 0];
      row = (1.0 - beta) * row + beta * rbfRow(side, c, p, nc);
      break;
    }
    moving_.push_back(v);
    rows.push_back(f * row);
    influence_[static_cast<std::size_t>(v)] = static_cast<float>(f);
  }
  weights_.resize(static_cast<Eigen::Index>(rows.size()), nc);
  for (std::size_t i = 0; i < rows.size(); ++i)
    weights_.row(static_cast<Eigen::Index>(i)) = rows[i];
}

void Deformer::deformInto(const Points3& mask, Vertices& out) const {
  const int nc = static_cast<int>(k0_.size());
  if (static_cast<int>(mask.size()) != nc)
    throw InvalidArgument("a control mask of " + std::to_string(mask.size()) +
                          " vertices, the standard mask has " + std::to_string(nc));
  Eigen::Matrix<double, Eigen::Dynamic, 3> delta(nc, 3);
  const Eigen::Matrix3d sr = avatarFromMask_.scale * avatarFromMask_.rotation;
  for (int i = 0; i < nc; ++i) delta.row(i) = (sr * (mask[i] - k0_[i])).transpose();
  const Eigen::Matrix<double, Eigen::Dynamic, 3> moved = weights_ * delta;
  out = rest_;
  for (std::size_t i = 0; i < moving_.size(); ++i)
    out.row(moving_[i]) += moved.row(static_cast<Eigen::Index>(i));
}

Vertices Deformer::deform(const Points3& mask) const {
  Vertices out;
  deformInto(mask, out);
  return out;
}

}  // namespace persona::avatar
