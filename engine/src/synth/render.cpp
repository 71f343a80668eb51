#include "render.h"

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <limits>

#include "persona/geometry/raster.h"

namespace persona::synth {

namespace {
constexpr double kZmin = -1e9;

struct Vertex {
  Eigen::Vector3d p;  // scan frame
  Eigen::Vector3f color;
  float eye;
};

}  // namespace

SubjectModel::SubjectModel(const Identity& identity) : rig_(identity) {
  nx_ = static_cast<int>(std::round(192.0 / step_)) + 1;
  ny_ = static_cast<int>(std::round(236.0 / step_)) + 1;
  const std::size_t n = static_cast<std::size_t>(nx_) * ny_;
  valid_.assign(n, 0);
  z0_.assign(n, 0.0f);
  lower_.assign(n, 0.0f);
  albedo_.assign(n, Eigen::Vector3f::Zero());
  eye_.assign(n, 0);
  for (int j = 0; j < ny_; ++j)
    for (int i = 0; i < nx_; ++i) {
      const std::size_t k = static_cast<std::size_t>(j) * nx_ + i;
      const double x = x0_ + i * step_, y = y1_ - j * step_;
      if (!rig_.onHead(x, y)) continue;
      valid_[k] = 1;
      z0_[k] = static_cast<float>(rig_.neutralZ(x, y));
      lower_[k] = static_cast<float>(rig_.lowerFace(x, y));
      albedo_[k] = rig_.albedo(x, y);
      eye_[k] = rig_.inEye(x, y) ? 1 : 0;
    }
  // Quads whose corners straddle the lip seam between the mouth corners open with the mouth.
  seam_.assign(n, 0);
  for (int j = 0; j + 1 < ny_; ++j)
    for (int i = 0; i + 1 < nx_; ++i) {
      const std::size_t k = static_cast<std::size_t>(j) * nx_ + i;
      const float a = lower_[k], b = lower_[k + 1], c = lower_[k + nx_], d = lower_[k + nx_ + 1];
      const float lo = std::min({a, b, c, d}), hi = std::max({a, b, c, d});
      if (hi - lo > 0.3f && rig_.betweenMouthCorners(x0_ + (i + 0.5) * step_)) seam_[k] = 1;
    }
}

Eigen::Vector3d SubjectModel::pose(const Activation& act, const Pose& p, double x, double y) const {
  const Eigen::Vector3d d = rig_.displacement(act, x, y);
  Eigen::Vector3d q(x + d.x(), y + d.y(), rig_.neutralZ(x, y) + d.z());
  if (p.occludeEye) {
    // A hand held over the subject's right eye: a flat occluder in front of the face.
    const double hx = -32.0 * rig_.identity().scale, hy = 32.0 * rig_.identity().scale;
    if (std::abs(x - hx) < 22.0 && std::abs(y - hy) < 18.0) q.z() = std::max(q.z(), 12.0);
  }
  return p.apply(q);
}

void SubjectModel::render(const Activation& act, const Pose& p, const Camera& camera,
                          const RenderSettings& settings, Rng& rng, BntGrid& grid,
                          RgbImage& image) const {
  draw(act, p, camera, settings, &rng, &grid, image);
}

void SubjectModel::renderPhoto(const Activation& act, const Pose& p, const Camera& camera,
                               int width, int height, RgbImage& image) const {
  RenderSettings settings;
  settings.imageWidth = width;
  settings.imageHeight = height;
  draw(act, p, camera, settings, nullptr, nullptr, image);
}

// The steps of draw(), in order.
namespace {
// Scratch buffers live per thread: allocating them per scan made page faults and
// zero-filling a third of the generator's time (perf).
struct Scratch {
  std::vector<Vertex> verts;
  std::vector<double> zbuf, ibuf;
  std::vector<char> cellOk, hole;
  std::vector<float> cellEye;
};

// Depth grid layout: fixed extent around the face, tall enough for the chin of a fully
// dropped jaw (AU27) on a large subject.
constexpr double kGx0 = -92.0, kGx1 = 92.0, kGy0 = -128.0, kGy1 = 106.0;

void layOutGrid(double cs, BntGrid& grid) {
  grid.cols = static_cast<int>(std::floor((kGx1 - kGx0) / cs)) + 1;
  grid.rows = static_cast<int>(std::floor((kGy1 - kGy0) / cs)) + 1;
  grid.zmin = kZmin;
}

// One triangle into the scanner grid (front faces; steep or opening-seam cells marked not
// measurable) and into the photo (the one software renderer, geometry/raster.h).
struct TriangleRaster {
  const std::vector<Vertex>& verts;
  const SubjectModel::Camera& camera;
  bool withGrid;
  double cs;
  const BntGrid& grid;
  Scratch& buf;
  RasterTarget& photo;
  const Eigen::Vector3f cavity{0.22f, 0.07f, 0.08f};

  void operator()(std::size_t ka, std::size_t kb, std::size_t kc, bool seamQuad) const {
    const Vertex& A = verts[ka];
    const Vertex& B = verts[kb];
    const Vertex& C = verts[kc];
    const Eigen::Vector3d nrm = (B.p - A.p).cross(C.p - A.p);
    const double len = nrm.norm();
    if (len < 1e-12) return;
    // Faces towards the camera have +z normals (counter-clockwise seen from +z).
    const double nz = nrm.z() / len;
    const bool open = seamQuad && (std::max({A.p.y(), B.p.y(), C.p.y()}) -
                                   std::min({A.p.y(), B.p.y(), C.p.y()})) > 1.6;
    const bool steep = nz < 0.28;
    if (nz > 0.0 && withGrid) {
      // Scanner grid.
      auto toCell = [&](const Eigen::Vector3d& q) {
        return Eigen::Vector2d((q.x() - kGx0) / cs + 0.5, (kGy1 - q.y()) / cs + 0.5);
      };
      rasterTriangle(toCell(A.p), toCell(B.p), toCell(C.p), grid.cols, grid.rows,
                     [&](int c, int r, double w0, double w1, double w2) {
                       const std::size_t k = static_cast<std::size_t>(r) * grid.cols + c;
                       const double z = w0 * A.p.z() + w1 * B.p.z() + w2 * C.p.z();
                       if (z <= buf.zbuf[k]) return;
                       buf.zbuf[k] = z;
                       buf.cellOk[k] = (!steep && !open) ? 1 : 0;
                       buf.cellEye[k] = static_cast<float>(w0 * A.eye + w1 * B.eye + w2 * C.eye);
                     });
    }
    // Photo.
    if (open)
      photo.drawTriangle(camera, A.p, B.p, C.p, cavity, cavity, cavity);
    else
      photo.drawTriangle(camera, A.p, B.p, C.p, A.color, B.color, C.color);
  }
};

// Scanner artefacts: cells not measurable, random dropouts, specular eyes, a few blobs.
void scannerHoles(const Scratch& buf, const BntGrid& grid, double dropoutRate, Rng& rng,
                  std::vector<char>& hole) {
  const std::size_t cells = grid.size();
  hole.assign(cells, 0);
  for (std::size_t k = 0; k < cells; ++k) {
    if (!buf.cellOk[k]) {
      hole[k] = 1;
      continue;
    }
    if (uniform01(rng) < dropoutRate) hole[k] = 1;
    if (buf.cellEye[k] > 0.5f && uniform01(rng) < 0.35) hole[k] = 1;
  }
  const int blobs = static_cast<int>(uniform(rng, 2, 6));
  for (int b = 0; b < blobs; ++b) {
    const int cr = static_cast<int>(uniform(rng, grid.rows * 0.2, grid.rows * 0.8));
    const int cc = static_cast<int>(uniform(rng, grid.cols * 0.25, grid.cols * 0.75));
    const double radius = uniform(rng, 1.0, 3.0);
    for (int r = cr - 4; r <= cr + 4; ++r)
      for (int c = cc - 4; c <= cc + 4; ++c)
        if (r >= 0 && c >= 0 && r < grid.rows && c < grid.cols &&
            std::hypot(r - cr, c - cc) <= radius)
          hole[static_cast<std::size_t>(r) * grid.cols + c] = 1;
  }
}

// The grid's planes: measured cells keep their depth (with the settings' depth noise), holes
// and, with holesOutsidePhoto, cells the camera does not see get the Bosphorus background
// value; every cell's U, V is where the camera sees it (holes at the backdrop depth).
void fillGrid(const std::vector<double>& zbuf, const std::vector<char>& hole,
              const SubjectModel::Camera& camera, const RenderSettings& settings,
              const RgbImage& image, Rng& rng, BntGrid& grid) {
  const double cs = settings.cellSize;
  const std::size_t cells = grid.size();
  for (auto* plane : {&grid.x, &grid.y, &grid.z, &grid.u, &grid.v}) plane->resize(cells);
  for (int r = 0; r < grid.rows; ++r)
    for (int c = 0; c < grid.cols; ++c) {
      const std::size_t k = grid.index(r, c);
      const double x = kGx0 + c * cs, y = kGy1 - r * cs;
      Eigen::Vector3d q(x, y, hole[k] ? -60.0 : zbuf[k]);
      const Eigen::Vector2d uv = camera.project(q);
      const bool unseen =
          settings.holesOutsidePhoto &&
          (uv.x() < 0 || uv.y() < 0 || uv.x() > image.width || uv.y() > image.height);
      if (!hole[k] && !unseen) {
        double z = zbuf[k];
        if (settings.depthNoise > 0)  // white noise and structured-light banding along y
          z += normal(rng, 0, settings.depthNoise) +
               0.5 * settings.depthNoise * std::sin(y * 6.283185307179586 / 3.5);
        grid.x[k] = x;
        grid.y[k] = y;
        grid.z[k] = z;
      } else {
        grid.x[k] = grid.y[k] = grid.z[k] = kZmin;
      }
      grid.u[k] = std::clamp(uv.x() / image.width, 0.0, 1.0);
      grid.v[k] = std::clamp(uv.y() / image.height, 0.0, 1.0);
    }
}
}  // namespace

void SubjectModel::draw(const Activation& act, const Pose& p, const Camera& camera,
                        const RenderSettings& settings, Rng* rng, BntGrid* gridOut,
                        RgbImage& image) const {
  static thread_local Scratch scratch;
  // 1. The canonical vertices deformed by the activation and posed.
  std::vector<Vertex>& verts = scratch.verts;
  verts.resize(valid_.size());
  for (int j = 0; j < ny_; ++j)
    for (int i = 0; i < nx_; ++i) {
      const std::size_t k = static_cast<std::size_t>(j) * nx_ + i;
      if (!valid_[k]) continue;
      const double x = x0_ + i * step_, y = y1_ - j * step_;
      const Eigen::Vector3d d = rig_.displacement(act, x, y);
      Eigen::Vector3d q(x + d.x(), y + d.y(), z0_[k] + d.z());
      if (p.occludeEye)
        q = pose(act, p, x, y);
      else
        q = p.apply(q);
      verts[k] = {q, albedo_[k], static_cast<float>(eye_[k])};
    }

  // 2. Buffers: the depth grid (a scratch grid when only the photo is wanted: its
  // rasterisation is skipped) and the photo (sized, backdrop painted).
  BntGrid scratchGrid;
  BntGrid& grid = gridOut ? *gridOut : scratchGrid;
  const double cs = settings.cellSize;
  layOutGrid(cs, grid);
  const std::size_t cells = gridOut ? grid.size() : 0;
  scratch.zbuf.assign(cells, -std::numeric_limits<double>::infinity());
  scratch.cellOk.assign(cells, 0);
  scratch.cellEye.assign(cells, 0.0f);
  RasterTarget photo(image, scratch.ibuf, settings.imageWidth, settings.imageHeight);

  // 3. Two triangles per quad of valid vertices.
  const TriangleRaster triangle{verts, camera, gridOut != nullptr, cs, grid, scratch, photo};
  for (int j = 0; j + 1 < ny_; ++j)
    for (int i = 0; i + 1 < nx_; ++i) {
      const std::size_t k = static_cast<std::size_t>(j) * nx_ + i;
      const std::size_t r = k + 1, d = k + nx_, dr = k + nx_ + 1;
      if (!valid_[k] || !valid_[r] || !valid_[d] || !valid_[dr]) continue;
      // Row j is above row j+1 (y decreases): (k, d, r) is counter-clockwise seen from +z.
      triangle(k, d, r, seam_[k]);
      triangle(r, d, dr, seam_[k]);
    }

  if (!gridOut) return;
  // 4. Scanner artefacts, then 5. the grid's planes.
  scannerHoles(scratch, grid, settings.dropoutRate, *rng, scratch.hole);
  fillGrid(scratch.zbuf, scratch.hole, camera, settings, image, *rng, grid);
}

}  // namespace persona::synth
