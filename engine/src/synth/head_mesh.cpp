#include "persona/synth/head_mesh.h"

#include <cmath>
#include <map>

#include "face_rig.h"
#include "persona/core/error.h"
#include "persona/mask/mask_topology.h"
#include "subject.h"

namespace persona::synth {

void HeadMeshOptions::check() const {
  PERSONA_CHECK_OPTION(step, step >= 0.5 && step <= 5.0, "must be in 0.5..5 mm");
  PERSONA_CHECK_OPTION(subject, subject >= -1, "must be a subject number, or -1");
}

namespace {
struct Builder {
  std::vector<Eigen::Vector3d> v;
  std::vector<Eigen::Vector3f> c;
  std::vector<std::array<int, 3>> t;
  int add(const Eigen::Vector3d& p, const Eigen::Vector3f& col) {
    v.push_back(p);
    c.push_back(col);
    return static_cast<int>(v.size()) - 1;
  }
};

// A UV sphere looking towards +z: white, with the iris and pupil on its front.
void addEyeball(Builder& b, const Eigen::Vector3d& centre, double radius,
                const Eigen::Vector3f& iris) {
  const int rings = 16, segments = 28;
  const double pi = 3.14159265358979323846;
  const int first = static_cast<int>(b.v.size());
  for (int r = 0; r <= rings; ++r) {
    const double th = pi * r / rings;  // 0 at the front pole (+z)
    for (int s = 0; s < segments; ++s) {
      const double ph = 2.0 * pi * s / segments;
      const Eigen::Vector3d d(std::sin(th) * std::cos(ph), std::sin(th) * std::sin(ph),
                              std::cos(th));
      Eigen::Vector3f col(0.93f, 0.91f, 0.88f);
      if (th < 0.22)
        col = Eigen::Vector3f(0.05f, 0.04f, 0.04f);
      else if (th < 0.5)
        col = iris;
      b.add(centre + radius * d, col);
    }
  }
  auto at = [&](int r, int s) { return first + r * segments + (s % segments); };
  for (int r = 0; r < rings; ++r)
    for (int s = 0; s < segments; ++s) {
      // Outward-facing: (r, s), (r+1, s), (r+1, s+1) is counter-clockwise seen from outside.
      if (r > 0) b.t.push_back({at(r, s), at(r + 1, s), at(r + 1, s + 1)});
      if (r + 1 < rings) b.t.push_back({at(r, s), at(r + 1, s + 1), at(r, s + 1)});
    }
}
}  // namespace

HeadMesh parametricHead(const HeadMeshOptions& o) {
  o.check();
  Identity id;
  if (o.subject >= 0) {
    id = subjectIdentity(o.seed, o.subject);
  } else {
    id.style.fill(Eigen::Vector3d::Ones());
    id.strength.fill(1.0);
  }
  const FaceRig rig(id);
  Builder b;
  const double step = o.step, x0 = -96.0, y1 = 108.0;
  const int nx = static_cast<int>(std::round(192.0 / step)) + 1;
  const int ny = static_cast<int>(std::round(236.0 / step)) + 1;
  auto X = [&](int i) { return x0 + i * step; };
  auto Y = [&](int j) { return y1 - j * step; };
  std::vector<int> front(static_cast<std::size_t>(nx) * ny, -1), back(front.size(), -1);
  auto idx = [&](int i, int j) { return static_cast<std::size_t>(j) * nx + i; };
  auto valid = [&](int i, int j) {
    return i >= 0 && j >= 0 && i < nx && j < ny && rig.onHead(X(i), Y(j));
  };
  for (int j = 0; j < ny; ++j)
    for (int i = 0; i < nx; ++i)
      if (valid(i, j))
        front[idx(i, j)] = b.add({X(i), Y(j), rig.neutralZ(X(i), Y(j))}, rig.albedo(X(i), Y(j)));
  // The back of the head: a dome behind the face's outline.
  double zRim = 0.0;
  int rimCount = 0;
  auto onOutline = [&](int i, int j) {
    return !valid(i - 1, j) || !valid(i + 1, j) || !valid(i, j - 1) || !valid(i, j + 1);
  };
  for (int j = 0; j < ny; ++j)
    for (int i = 0; i < nx; ++i)
      if (front[idx(i, j)] >= 0 && onOutline(i, j)) {
        zRim += b.v[static_cast<std::size_t>(front[idx(i, j)])].z();
        ++rimCount;
      }
  zRim /= std::max(1, rimCount);
  const Eigen::Vector3f hair = (0.55 * id.brows + 0.45 * id.skin).cast<float>();
  for (int j = 0; j < ny; ++j)
    for (int i = 0; i < nx; ++i)
      if (front[idx(i, j)] >= 0) {
        const double r2 = std::min(1.0, rig.headRadius2(X(i), Y(j)));
        const double zf = b.v[static_cast<std::size_t>(front[idx(i, j)])].z();
        const double z = std::min(zf - 2.0, zRim - 1.3 * id.depth * std::sqrt(1.0 - r2));
        back[idx(i, j)] = b.add({X(i), Y(j), z}, hair);
      }
  // Face triangles, except across the lip seam between the corners and in the eyes.
  std::map<std::pair<int, int>, int> edgeUse;
  std::vector<std::array<int, 3>> faceTris;
  for (int j = 0; j + 1 < ny; ++j)
    for (int i = 0; i + 1 < nx; ++i) {
      const int k = front[idx(i, j)], r = front[idx(i + 1, j)], d = front[idx(i, j + 1)],
                dr = front[idx(i + 1, j + 1)];
      if (k < 0 || r < 0 || d < 0 || dr < 0) continue;
      b.t.push_back({back[idx(i, j)], back[idx(i + 1, j)], back[idx(i, j + 1)]});
      b.t.push_back({back[idx(i + 1, j)], back[idx(i + 1, j + 1)], back[idx(i, j + 1)]});
      const double lk = rig.lowerFace(X(i), Y(j)), lr = rig.lowerFace(X(i + 1), Y(j)),
                   ld = rig.lowerFace(X(i), Y(j + 1)), ldr = rig.lowerFace(X(i + 1), Y(j + 1));
      if (std::max({lk, lr, ld, ldr}) - std::min({lk, lr, ld, ldr}) > 0.3 &&
          rig.betweenMouthCorners(X(i) + 0.5 * step))
        continue;
      if (rig.inEye(X(i), Y(j)) || rig.inEye(X(i + 1), Y(j)) || rig.inEye(X(i), Y(j + 1)) ||
          rig.inEye(X(i + 1), Y(j + 1)))
        continue;
      faceTris.push_back({k, d, r});
      faceTris.push_back({r, d, dr});
    }
  for (const auto& t : faceTris)
    for (int e = 0; e < 3; ++e) ++edgeUse[{t[e], t[(e + 1) % 3]}];
  // Stitch the outline: a face edge u → w used once, both ends on the outline.
  std::vector<int> backOf(b.v.size(), -1), onRim(b.v.size(), 0);
  for (int j = 0; j < ny; ++j)
    for (int i = 0; i < nx; ++i)
      if (front[idx(i, j)] >= 0) {
        backOf[static_cast<std::size_t>(front[idx(i, j)])] = back[idx(i, j)];
        onRim[static_cast<std::size_t>(front[idx(i, j)])] = onOutline(i, j);
      }
  for (const auto& t : faceTris) {
    b.t.push_back(t);
    for (int e = 0; e < 3; ++e) {
      const int u = t[e], w = t[(e + 1) % 3];
      if (edgeUse.count({w, u}) || !onRim[u] || !onRim[w]) continue;
      const int ub = backOf[u], wb = backOf[w];
      b.t.push_back({w, u, ub});
      b.t.push_back({w, ub, wb});
    }
  }
  // The control mask at rest on the surface.
  const MaskTopology& k0 = MaskTopology::standard();
  const Points2 xy = k0.derive2D(rig.ibug());
  HeadMesh h;
  for (const auto& p : xy) h.mask.emplace_back(p.x(), p.y(), rig.neutralZ(p.x(), p.y()));
  // Rigid parts: eyeballs behind the openings, a dark cavity behind the lips.
  const int rigidFirst = static_cast<int>(b.v.size());
  for (const auto& [inner, outer] : {std::pair{39, 36}, std::pair{42, 45}}) {
    const Eigen::Vector2d c2 = 0.5 * (rig.ibug()[inner] + rig.ibug()[outer]);
    const double radius = 0.42 * (rig.ibug()[inner] - rig.ibug()[outer]).norm();
    const double zc = rig.neutralZ(c2.x(), c2.y()) - radius - 0.4;
    addEyeball(b, {c2.x(), c2.y(), zc}, radius, id.iris.cast<float>());
  }
  {
    const Eigen::Vector2d m = 0.5 * (rig.ibug()[62] + rig.ibug()[66]);
    const double hw = 0.65 * (rig.ibug()[54] - rig.ibug()[48]).norm();
    const double z = rig.neutralZ(m.x(), m.y()) - 22.0;
    const Eigen::Vector3f dark(0.22f, 0.07f, 0.08f);
    const int a = b.add({m.x() - hw, m.y() + 10.0, z}, dark);
    const int c = b.add({m.x() + hw, m.y() + 10.0, z}, dark);
    const int d = b.add({m.x() - hw, m.y() - 28.0, z}, dark);
    const int e = b.add({m.x() + hw, m.y() - 28.0, z}, dark);
    b.t.push_back({a, d, c});
    b.t.push_back({c, d, e});
  }
  // Keep only vertices in a triangle (grid points inside the eye openings are in none).
  std::vector<int> remap(b.v.size(), -1);
  for (const auto& t : b.t)
    for (int k : t) remap[static_cast<std::size_t>(k)] = 0;
  int used = 0, newRigidFirst = 0;
  for (std::size_t i = 0; i < b.v.size(); ++i) {
    if (static_cast<int>(i) == rigidFirst) newRigidFirst = used;
    if (remap[i] == 0) remap[i] = used++;
  }
  h.rigid.push_back({newRigidFirst, used - newRigidFirst});
  h.vertices.resize(used, 3);
  h.colours.resize(used, 3);
  for (std::size_t i = 0; i < b.v.size(); ++i) {
    if (remap[i] < 0) continue;
    h.vertices.row(remap[i]) = b.v[i].transpose();
    h.colours.row(remap[i]) = b.c[i].transpose();
  }
  h.triangles.resize(static_cast<Eigen::Index>(b.t.size()), 3);
  for (std::size_t i = 0; i < b.t.size(); ++i)
    for (int k = 0; k < 3; ++k)
      h.triangles(static_cast<Eigen::Index>(i), k) = remap[static_cast<std::size_t>(b.t[i][k])];
  return h;
}

}  // namespace persona::synth
