#include "persona/learn/pose.h"

#include <Eigen/Geometry>
#include <Eigen/LU>
#include <Eigen/SVD>
#include <algorithm>
#include <cmath>
#include <limits>
#include <opencv2/calib3d.hpp>
#include <opencv2/core.hpp>

#include "orthographic_fit.h"
#include "persona/core/error.h"
#include "persona/learn/model.h"
#include "persona/mask/mask_topology.h"

namespace persona {

namespace {
// OpenCV's camera axes (y down, z away) from the mask frame's (y up, z towards the viewer).
const Eigen::Matrix3d kCvFromMask = Eigen::Vector3d(1.0, -1.0, -1.0).asDiagonal();

// The pose as a rotation of the mask frame: Y = R · X for K0's vertices X (y up), so that
// flipImageY(image) ≈ s · xy(R · X) + c under a scaled orthographic camera.
Eigen::Matrix3d maskRotation(const HeadRotation& pose) {
  return kCvFromMask * pose.camera_from_head * kCvFromMask;
}

bool finitePoints(const Points2& p) {
  return std::all_of(p.begin(), p.end(), [](const Point2& q) { return q.allFinite(); });
}
}  // namespace

Eigen::Vector3d HeadRotation::eulerXYZ() const {
  const Eigen::Matrix3d& r = camera_from_head;
  const double b = std::asin(std::clamp(r(0, 2), -1.0, 1.0));
  return {std::atan2(-r(1, 2), r(2, 2)), b, std::atan2(-r(0, 1), r(0, 0))};
}

HeadRotation HeadRotation::fromEulerXYZ(const Eigen::Vector3d& a, const Eigen::Vector3d& t) {
  HeadRotation h;
  const Eigen::Matrix3d rx = Eigen::AngleAxisd(a.x(), Eigen::Vector3d::UnitX()).toRotationMatrix();
  const Eigen::Matrix3d ry = Eigen::AngleAxisd(a.y(), Eigen::Vector3d::UnitY()).toRotationMatrix();
  const Eigen::Matrix3d rz = Eigen::AngleAxisd(a.z(), Eigen::Vector3d::UnitZ()).toRotationMatrix();
  h.camera_from_head = rx * ry * rz;
  h.translation = t;
  return h;
}

Eigen::Vector3d HeadRotation::yawPitchRollDegrees() const {
  const Eigen::Vector3d e = eulerXYZ() * (180.0 / M_PI);
  return {e.y(), e.x(), e.z()};
}

PinholeCamera PinholeCamera::forImage(int width, int height, const Points2& points) {
  PinholeCamera c;
  if (width > 0 && height > 0) {
    c.focal = std::max(width, height);
    c.cx = width / 2.0;
    c.cy = height / 2.0;
    return c;
  }
  Eigen::Vector2d lo = Eigen::Vector2d::Constant(std::numeric_limits<double>::max());
  Eigen::Vector2d hi = -lo;
  for (const auto& p : points) {
    lo = lo.cwiseMin(p);
    hi = hi.cwiseMax(p);
  }
  const Eigen::Vector2d centre = (lo + hi) / 2.0;
  c.focal = std::max(3.0 * (hi - lo).maxCoeff(), 1.0);
  c.cx = centre.x();
  c.cy = centre.y();
  return c;
}

namespace {
// The head's 3D points: its own, or K0's.
const Points3& headPoints(const Points3* head) {
  if (head && head->size() < static_cast<std::size_t>(ibug::kCount))
    throw InvalidArgument("a head shape needs 68 points, got " + std::to_string(head->size()));
  return head ? *head : MaskTopology::standard().neutral();
}

std::optional<HeadRotation> orthographicPose(const Points2& image, const PinholeCamera& camera,
                                             const Points3& k0) {
  Points2 p;
  Points3 x;
  for (int i : kPosePoints) {
    p.push_back(flipImageY(image[static_cast<std::size_t>(i)]));
    x.push_back(k0[static_cast<std::size_t>(i)]);
  }
  const std::optional<detail::OrthographicCamera> c = detail::fitOrthographic(p, x);
  if (!c) return std::nullopt;
  Eigen::Matrix3d r;
  r.topRows<2>() = c->rows;
  r.row(2) = c->view().transpose();
  HeadRotation h;
  h.camera_from_head = kCvFromMask * r * kCvFromMask;
  // Where K0's origin projects (image pixels), and the distance at which the camera's focal
  // length gives the fitted scale.
  const Eigen::Vector2d origin = flipImageY(c->t);
  const double s = c->scale;
  h.translation =
      Eigen::Vector3d((origin.x() - camera.cx) / s, (origin.y() - camera.cy) / s, camera.focal / s);
  h.rms = c->rms;
  if (!h.camera_from_head.allFinite()) return std::nullopt;
  return h;
}
}  // namespace

std::optional<HeadRotation> estimateHeadPose(const Points2& image, const PinholeCamera& camera,
                                             const HeadRotation* previous, PoseFit fit,
                                             const Points3* head) {
  if (image.size() < static_cast<std::size_t>(ibug::kCount) || !finitePoints(image))
    return std::nullopt;
  const Points3& k0 = headPoints(head);
  if (fit == PoseFit::Orthographic) return orthographicPose(image, camera, k0);
  std::vector<cv::Point3d> object;
  std::vector<cv::Point2d> pixels;
  for (int i : kPosePoints) {
    const Eigen::Vector3d x = kCvFromMask * k0[static_cast<std::size_t>(i)];
    object.emplace_back(x.x(), x.y(), x.z());
    pixels.emplace_back(image[static_cast<std::size_t>(i)].x(),
                        image[static_cast<std::size_t>(i)].y());
  }
  const cv::Matx33d k(camera.focal, 0, camera.cx, 0, camera.focal, camera.cy, 0, 0, 1);
  cv::Mat rvec, tvec;
  bool ok = false;
  try {
    if (previous) {
      cv::Mat r(3, 3, CV_64F);
      for (int i = 0; i < 3; ++i)
        for (int j = 0; j < 3; ++j) r.at<double>(i, j) = previous->camera_from_head(i, j);
      cv::Rodrigues(r, rvec);
      tvec = (cv::Mat_<double>(3, 1) << previous->translation.x(), previous->translation.y(),
              previous->translation.z());
      ok = cv::solvePnP(object, pixels, k, cv::noArray(), rvec, tvec, true, cv::SOLVEPNP_ITERATIVE);
    }
    if (!ok)
      ok = cv::solvePnP(object, pixels, k, cv::noArray(), rvec, tvec, false, cv::SOLVEPNP_SQPNP);
  } catch (const cv::Exception&) {
    return std::nullopt;
  }
  if (!ok) return std::nullopt;
  cv::Mat r;
  cv::Rodrigues(rvec, r);
  HeadRotation h;
  for (int i = 0; i < 3; ++i) {
    for (int j = 0; j < 3; ++j) h.camera_from_head(i, j) = r.at<double>(i, j);
    h.translation[i] = tvec.at<double>(i, 0);
  }
  if (!h.camera_from_head.allFinite() || !h.translation.allFinite() || h.translation.z() <= 0)
    return std::nullopt;
  std::vector<cv::Point2d> back;
  cv::projectPoints(object, rvec, tvec, k, cv::noArray(), back);
  double sum = 0;
  for (std::size_t i = 0; i < back.size(); ++i) {
    const double dx = back[i].x - pixels[i].x, dy = back[i].y - pixels[i].y;
    sum += dx * dx + dy * dy;
  }
  h.rms = std::sqrt(sum / static_cast<double>(back.size()));
  return h;
}

Points2 frontalize(const Points2& image, const HeadRotation& pose, const Points3* head) {
  if (image.size() < static_cast<std::size_t>(ibug::kCount))
    throw DataError("registration needs 68 landmarks, got " + std::to_string(image.size()));
  const Eigen::Matrix3d r = maskRotation(pose);
  const Points3& k0 = headPoints(head);
  // Scaled orthographic camera on the stable points: flipImageY(p) ≈ s · xy(R·X) + c.
  Point2 pMean = Point2::Zero(), yMean = Point2::Zero();
  constexpr double n = static_cast<double>(MaskTopology::kStablePoints.size());
  for (int i : MaskTopology::kStablePoints) {
    pMean += flipImageY(image[static_cast<std::size_t>(i)]);
    yMean += (r * k0[static_cast<std::size_t>(i)]).head<2>();
  }
  pMean /= n;
  yMean /= n;
  double num = 0, den = 0;
  for (int i : MaskTopology::kStablePoints) {
    const Point2 dp = flipImageY(image[static_cast<std::size_t>(i)]) - pMean;
    const Point2 dy = (r * k0[static_cast<std::size_t>(i)]).head<2>() - yMean;
    num += dp.dot(dy);
    den += dy.squaredNorm();
  }
  if (!(num > 0) || !(den > 0) || !std::isfinite(num))
    throw DataError("the frame cannot be registered on its stable points: they coincide");
  const double s = num / den;
  const Point2 c = pMean - s * yMean;
  const Eigen::Matrix3d back = r.transpose();
  Points2 out(image.size());
  for (std::size_t i = 0; i < image.size(); ++i) {
    // Depth from K0 rotated by the pose (the derived and extra points have none: K0's
    // nose-tip depth, which only shifts them, is used beyond the 68).
    const double z = i < k0.size() && i < static_cast<std::size_t>(ibug::kCount)
                         ? (r * k0[i]).z()
                         : (r * k0[ibug::kNoseTip]).z();
    Eigen::Vector3d q;
    q.head<2>() = (flipImageY(image[i]) - c) / s;
    q.z() = z;
    out[i] = (back * q).head<2>();
  }
  return out;
}

Points2 toReferenceFrame3D(const Points2& image, const HeadRotation& pose, const Points2& reference,
                           const Points3* head) {
  return uprightToReferenceFrame(frontalize(image, pose, head), reference);
}

}  // namespace persona
