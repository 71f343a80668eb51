#include "persona/learn/shape_from_motion.h"

#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>
#include <Eigen/Geometry>
#include <Eigen/LU>
#include <Eigen/SVD>
#include <algorithm>
#include <cmath>
#include <cstdio>

#include "orthographic_fit.h"
#include "persona/core/error.h"
#include "persona/geometry/procrustes.h"
#include "persona/mask/mask_topology.h"

namespace persona {

namespace {
// One frame's scaled orthographic camera (fitOrthographic): upright image point ≈ m · X + t.
struct Camera {
  Eigen::Matrix<double, 2, 3> m;
  Eigen::Vector2d t;
  Eigen::Vector3d view;  // the direction the face is seen along
  double rms = 0.0;      // pixels
};

// The camera of one frame, fitted on the points 'inlier' marks when it marks at least six and
// that fit is not degenerate, on all points otherwise; 'rms' is over all 68 points either way,
// so that frames compare. 'distances', when given, receives each point's reprojection distance.
bool fitCamera(const Points2& upright, const Points3& shape, Camera& c,
               const std::vector<char>* inlier = nullptr, double* distances = nullptr) {
  std::optional<detail::OrthographicCamera> f;
  if (inlier && std::count(inlier->begin(), inlier->end(), 1) >= 6)
    f = detail::fitOrthographic(upright, shape, inlier);
  if (!f) f = detail::fitOrthographic(upright, shape);
  if (!f) return false;
  c = {f->m(), f->t, f->view(), 0.0};
  double sum = 0.0;
  for (std::size_t i = 0; i < shape.size(); ++i) {
    const double d2 = (c.m * shape[i] + c.t - upright[i]).squaredNorm();
    sum += d2;
    if (distances) distances[i] = std::sqrt(d2);
  }
  c.rms = std::sqrt(sum / static_cast<double>(shape.size()));
  return std::isfinite(c.rms);
}

double median(std::vector<double> v) {
  if (v.empty()) return 0.0;
  const auto mid = v.begin() + static_cast<std::ptrdiff_t>(v.size() / 2);
  std::nth_element(v.begin(), mid, v.end());
  return *mid;
}

Points3 stablePart(const Points3& p) {
  Points3 out;
  for (int i : MaskTopology::kStablePoints) out.push_back(p[static_cast<std::size_t>(i)]);
  return out;
}

// 'shape' moved onto the prior by the similarity on the stable points.
Points3 ontoPrior(Points3 shape, const Points3& prior) {
  const ProcrustesFit<3> fit = procrustes(stablePart(shape), stablePart(prior));
  for (Point3& p : shape) p = fit.to_from_from.apply(p);
  return shape;
}

double rmsDistance(const Points3& a, const Points3& b) {
  double s = 0.0;
  for (std::size_t i = 0; i < a.size(); ++i) s += (a[i] - b[i]).squaredNorm();
  return std::sqrt(s / static_cast<double>(a.size()));
}

// The closed form (Tomasi–Kanade): the centred points of the frames, stacked, are of rank 3
// under orthographic cameras; their best rank-3 factorisation gives cameras and shape up to
// an invertible 3×3 map Q, which is fixed by asking every camera's two rows to be orthogonal
// and of equal length (a linear least-squares problem in Q·Qᵀ). The shape's mirror image fits
// as well: the one nearer the prior is kept. The prior itself when the problem is degenerate
// (no rotation: Q·Qᵀ is not positive definite).
Points3 factorize(const std::vector<Points2>& frames, const std::vector<std::size_t>& used,
                  const Points3& prior) {
  const Eigen::Index n = static_cast<Eigen::Index>(prior.size());
  const Eigen::Index rows = 2 * static_cast<Eigen::Index>(used.size());
  Eigen::MatrixXd w(rows, n);
  for (std::size_t k = 0; k < used.size(); ++k) {
    const Points2& p = frames[used[k]];
    Eigen::Vector2d c = Eigen::Vector2d::Zero();
    for (const Point2& q : p) c += q;
    c /= static_cast<double>(n);
    for (Eigen::Index i = 0; i < n; ++i) {
      w(2 * static_cast<Eigen::Index>(k), i) = p[static_cast<std::size_t>(i)].x() - c.x();
      w(2 * static_cast<Eigen::Index>(k) + 1, i) = p[static_cast<std::size_t>(i)].y() - c.y();
    }
  }
  const Eigen::BDCSVD<Eigen::MatrixXd> svd(w, Eigen::ComputeThinU | Eigen::ComputeThinV);
  const Eigen::Vector3d root = svd.singularValues().head<3>().cwiseSqrt();
  const Eigen::MatrixXd m = svd.matrixU().leftCols<3>() * root.asDiagonal();
  const Eigen::MatrixXd x = root.asDiagonal() * svd.matrixV().leftCols<3>().transpose();
  auto g = [](const Eigen::Vector3d& a, const Eigen::Vector3d& b) {
    Eigen::Matrix<double, 1, 6> r;
    r << a.x() * b.x(), a.x() * b.y() + a.y() * b.x(), a.x() * b.z() + a.z() * b.x(), a.y() * b.y(),
        a.y() * b.z() + a.z() * b.y(), a.z() * b.z();
    return r;
  };
  Eigen::MatrixXd a(rows, 6);
  for (Eigen::Index k = 0; k < rows / 2; ++k) {
    const Eigen::Vector3d u = m.row(2 * k).transpose(), v = m.row(2 * k + 1).transpose();
    a.row(2 * k) = g(u, u) - g(v, v);
    a.row(2 * k + 1) = g(u, v);
  }
  const Eigen::JacobiSVD<Eigen::MatrixXd> nullspace(a, Eigen::ComputeFullV);
  const Eigen::Matrix<double, 6, 1> l = nullspace.matrixV().col(5);
  Eigen::Matrix3d ll;
  ll << l[0], l[1], l[2], l[1], l[3], l[4], l[2], l[4], l[5];
  if (ll.trace() < 0) ll = -ll;
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eig(ll);
  if (eig.eigenvalues().minCoeff() <= 1e-6 * eig.eigenvalues().maxCoeff()) return prior;
  const Eigen::Matrix3d q = eig.eigenvectors() * eig.eigenvalues().cwiseSqrt().asDiagonal();
  const Eigen::Matrix3d qInv = q.inverse();
  Points3 shape(prior.size()), mirror(prior.size());
  for (Eigen::Index i = 0; i < n; ++i) {
    const Eigen::Vector3d p = qInv * x.col(i);
    shape[static_cast<std::size_t>(i)] = p;
    mirror[static_cast<std::size_t>(i)] = Eigen::Vector3d(p.x(), p.y(), -p.z());
  }
  shape = ontoPrior(shape, prior);
  mirror = ontoPrior(mirror, prior);
  return rmsDistance(shape, prior) <= rmsDistance(mirror, prior) ? shape : mirror;
}
// One rigid shape fitted to the frames 'subset' (every frame when empty): the closed form on
// the frames kept, then alternating least squares from it, in two rounds (the second starts
// from the frames the first found to fit). 'used': the frames kept at the end, 'cams' the
// cameras of every frame of the subset.
struct RigidFit {
  Points3 shape;
  std::vector<std::size_t> used;
  std::vector<Camera> cams;
};

RigidFit fitRigid(const std::vector<Points2>& frames, std::vector<std::size_t> subset,
                  const Points3& prior, const ShapeFromMotionOptions& o) {
  const std::size_t n = prior.size();
  if (subset.empty())
    for (std::size_t f = 0; f < frames.size(); ++f) subset.push_back(f);
  RigidFit fit;
  fit.cams.resize(frames.size());
  std::vector<Camera>& cams = fit.cams;
  std::vector<char> ok(frames.size(), 0);
  std::vector<std::size_t>& used = fit.used;
  used = subset;
  Points3 shape = prior;
  // Per frame and point: whether the point takes part (see below) and its distance from the
  // shape by the frame's camera (frame f's at f·n, filled by fitCamera); per point its limit;
  // per frame mᵀm.
  std::vector<std::vector<char>> inlier(frames.size());
  std::vector<double> distance(frames.size() * n), pointLimit(n), scratch;
  std::vector<Eigen::Matrix3d> mtm(frames.size());
  for (int round = 0; round < 2 && static_cast<int>(used.size()) >= o.minFrames; ++round) {
    shape = factorize(frames, used, prior);
    for (std::size_t f : subset) inlier[f].assign(n, 1);
    for (int it = 0; it < o.iterations; ++it) {
      std::vector<double> errors;
      for (std::size_t f : subset) {
        ok[f] = fitCamera(frames[f], shape, cams[f], &inlier[f], &distance[f * n]);
        if (ok[f]) errors.push_back(cams[f].rms);
      }
      const double limit = o.outlierFactor * median(errors);
      used.clear();
      for (std::size_t f : subset)
        if (ok[f] && cams[f].rms <= limit) used.push_back(f);
      if (static_cast<int>(used.size()) < o.minFrames) break;
      // A point farther from the shape than outlierFactor times that point's median distance
      // over the kept frames (the median taken as at least 0.25 px) is left out of the point's
      // position and of the frame's camera: a lip parted, a corner pulled in a frame the caller
      // took for neutral moves a few points by a few pixels, too little to reject the frame,
      // enough to bend exactly those points. Every frame of the subset with a camera is marked
      // by the same limits, so that a frame left out as a whole is judged again by this shape
      // (the distances are its camera fit's).
      for (std::size_t i = 0; i < n; ++i) {
        scratch.clear();
        for (std::size_t f : used) scratch.push_back(distance[f * n + i]);
        pointLimit[i] = o.outlierFactor * std::max(median(scratch), 0.25);
      }
      for (std::size_t f : subset)
        if (ok[f])
          for (std::size_t i = 0; i < n; ++i)
            inlier[f][i] = distance[f * n + i] <= pointLimit[i] ? 1 : 0;
      // Per point: min Σ_f ‖m_f X + t_f − p_f‖² + λ ‖X − prior‖² over the frames where it is an
      // inlier, λ = σ² / priorSd² with σ the frames' typical reprojection error per coordinate
      // (a frame's RMS is per point, of two coordinates: √2 σ), the prior then weighing as a
      // Gaussian of priorSd.
      const double sigma = std::max(median(errors), 0.25) / std::sqrt(2.0);
      const double lambda = sigma * sigma / (o.priorSd * o.priorSd);
      for (std::size_t f : used) mtm[f] = cams[f].m.transpose() * cams[f].m;
      Points3 next(n);
      for (std::size_t i = 0; i < n; ++i) {
        Eigen::Matrix3d h = lambda * Eigen::Matrix3d::Identity();
        Eigen::Vector3d b = lambda * prior[i];
        for (std::size_t f : used) {
          if (!inlier[f][i]) continue;
          h += mtm[f];
          b += cams[f].m.transpose() * (frames[f][i] - cams[f].t);
        }
        next[i] = h.ldlt().solve(b);
      }
      shape = ontoPrior(next, prior);
    }
  }
  fit.shape = std::move(shape);
  return fit;
}

// The RMS angle (degrees) of the frames' view directions about their mean.
double spreadDegrees(const std::vector<Camera>& cams, const std::vector<std::size_t>& which) {
  if (which.empty()) return 0.0;
  Eigen::Vector3d mean = Eigen::Vector3d::Zero();
  for (std::size_t f : which) mean += cams[f].view;
  mean.normalize();
  double angles = 0.0;
  for (std::size_t f : which) {
    const double a = std::acos(std::clamp(cams[f].view.dot(mean), -1.0, 1.0));
    angles += a * a;
  }
  return std::sqrt(angles / static_cast<double>(which.size())) * 180.0 / M_PI;
}

std::string headTurnsTooLittle(double spread, const ShapeFromMotionOptions& o) {
  char why[128];
  std::snprintf(why, sizeof why, "the head turns by %.1f° (RMS), %.1f° needed", spread,
                o.minSpreadDegrees);
  return why;
}

// The RMS reprojection error of 'shape' on the frames 'which', each by its own camera fitted on
// all points (no point left out: the cross-validation's two shapes are judged alike).
double reprojection(const std::vector<Points2>& frames, const std::vector<std::size_t>& which,
                    const Points3& shape) {
  double sum = 0.0;
  int count = 0;
  for (std::size_t f : which) {
    Camera c;
    if (!fitCamera(frames[f], shape, c)) continue;
    sum += c.rms * c.rms;
    ++count;
  }
  return count ? std::sqrt(sum / count) : 0.0;
}
}  // namespace

MotionShape shapeFromMotion(const std::vector<Points2>& imagePoints, const Points3& prior,
                            const ShapeFromMotionOptions& o) {
  constexpr std::size_t n = ibug::kCount;
  if (prior.size() != n ||
      !std::all_of(prior.begin(), prior.end(), [](const Point3& p) { return p.allFinite(); }))
    throw InvalidArgument("the prior shape needs 68 finite iBUG points, got " +
                          std::to_string(prior.size()));
  MotionShape r;
  r.points = prior;
  std::vector<Points2> frames;
  for (const Points2& p : imagePoints) {
    if (p.size() < n) continue;
    Points2 up(n);
    bool finite = true;
    for (std::size_t i = 0; i < n; ++i) {
      up[i] = flipImageY(p[i]);
      finite = finite && up[i].allFinite();
    }
    if (finite) frames.push_back(std::move(up));
  }
  r.framesGiven = static_cast<int>(frames.size());
  auto notRecovered = [&](std::string why) {
    r.points = prior;
    r.recovered = false;
    r.depthChange = 0.0;
    r.reason = std::move(why);
    return r;
  };
  // Half of the frames check the depth fitted to the other half: twice the minimum.
  if (r.framesGiven < 2 * o.minFrames)
    return notRecovered(std::to_string(r.framesGiven) + " still frames, " +
                        std::to_string(2 * o.minFrames) + " needed");

  // A cheap look first: the frames' views against the prior's shape. A head that turns by
  // less than a fraction of the limit there is not fitted at all (on a frontal video the fit
  // is most of what drive spends); above it, the fitted shape's own views decide.
  {
    std::vector<Camera> rough(frames.size());
    std::vector<std::size_t> seen;
    for (std::size_t f = 0; f < frames.size(); ++f)
      if (fitCamera(frames[f], prior, rough[f])) seen.push_back(f);
    const double spread = spreadDegrees(rough, seen);
    if (spread < o.quickRejectFraction * o.minSpreadDegrees) {
      r.spreadDegrees = spread;
      return notRecovered(headTurnsTooLittle(spread, o));
    }
  }

  const RigidFit all = fitRigid(frames, {}, prior, o);
  const std::vector<std::size_t>& used = all.used;
  const std::vector<Camera>& cams = all.cams;
  Points3 shape = all.shape;
  r.framesUsed = static_cast<int>(used.size());
  if (r.framesUsed < 2 * o.minFrames)
    return notRecovered(std::to_string(r.framesUsed) + " frames fit one rigid shape, " +
                        std::to_string(2 * o.minFrames) + " needed");
  double rms = 0.0;
  for (std::size_t f : used) rms += cams[f].rms * cams[f].rms;
  r.spreadDegrees = spreadDegrees(cams, used);
  r.rms = std::sqrt(rms / static_cast<double>(used.size()));
  if (r.spreadDegrees < o.minSpreadDegrees)
    return notRecovered(headTurnsTooLittle(r.spreadDegrees, o));
  // Two-fold cross-validation of the depth: a shape fitted to every other block of used frames
  // predicts the other blocks, against the same shape with the prior's depth. Blocks, not
  // single frames, because neighbouring video frames show nearly the same view with
  // correlated tracker error.
  std::vector<std::size_t> half[2];
  for (std::size_t k = 0; k < used.size(); ++k)
    half[(k / static_cast<std::size_t>(o.crossValidationBlock)) % 2].push_back(used[k]);
  double own = 0.0, flat = 0.0;
  for (int k = 0; k < 2; ++k) {
    const RigidFit part = fitRigid(frames, half[k], prior, o);
    if (half[1 - k].empty() || static_cast<int>(part.used.size()) < o.minFrames)
      return notRecovered("too few frames fit one rigid shape in half of them (" +
                          std::to_string(part.used.size()) + ", " + std::to_string(o.minFrames) +
                          " needed) to check the depth on the other half");
    Points3 withPriorDepth = part.shape;
    for (std::size_t i = 0; i < n; ++i) withPriorDepth[i].z() = prior[i].z();
    own += std::pow(reprojection(frames, half[1 - k], part.shape), 2);
    flat += std::pow(reprojection(frames, half[1 - k], withPriorDepth), 2);
  }
  r.heldOutRms = std::sqrt(own / 2.0);
  r.heldOutPriorDepthRms = std::sqrt(flat / 2.0);
  if (!(r.heldOutRms < r.heldOutPriorDepthRms)) {
    char why[200];
    std::snprintf(why, sizeof why,
                  "its depth predicts the frames it was not fitted to no better than the "
                  "prior's (held-out reprojection %.2f px, %.2f px with the prior's depth)",
                  r.heldOutRms, r.heldOutPriorDepthRms);
    return notRecovered(why);
  }
  r.points = std::move(shape);
  r.recovered = true;
  for (std::size_t i = 0; i < n; ++i) r.depthChange += std::abs(r.points[i].z() - prior[i].z());
  r.depthChange /= static_cast<double>(n);
  return r;
}

}  // namespace persona
