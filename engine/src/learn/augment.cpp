#include "persona/learn/augment.h"

#include <Eigen/Geometry>

#include "persona/core/error.h"
#include "persona/core/text.h"
#include "persona/learn/model.h"

namespace persona {

void AugmentOptions::check() const {
  PERSONA_CHECK_OPTION(copies, copies >= 0 && copies <= kMaxCopies,
                       "must be 0.." + std::to_string(kMaxCopies));
  PERSONA_CHECK_OPTION(rotation, rotation >= 0 && rotation <= kMaxRotation,
                       "must be 0.." + text::formatDouble(kMaxRotation) + " degrees");
  PERSONA_CHECK_OPTION(scale, scale >= 0 && scale <= 0.5, "must be 0..0.5");
  PERSONA_CHECK_OPTION(shift, shift >= 0 && shift <= 1, "must be 0..1");
  PERSONA_CHECK_OPTION(noise, noise >= 0 && noise <= kMaxNoise,
                       "must be 0.." + text::formatDouble(kMaxNoise));
  PERSONA_CHECK_OPTION(lipClosure, lipClosure >= 0 && lipClosure <= kMaxLipClosure,
                       "must be 0.." + text::formatDouble(kMaxLipClosure));
  // Closure acts on the augmented copies only: without them it would be dropped unseen.
  PERSONA_CHECK_OPTION(lipClosure, lipClosure == 0 || copies > 0,
                       "needs augmented copies (copies > 0)");
}

Points2 augmentPoints(const Points3& mask3d, const Points2& registered, const AugmentOptions& o,
                      Rng& rng) {
  if (mask3d.size() < static_cast<std::size_t>(ibug::kCount) ||
      registered.size() < static_cast<std::size_t>(ibug::kCount))
    throw InvalidArgument("augmentation needs the 68 points in 3D and 2D");
  constexpr double kDeg = 3.14159265358979323846 / 180.0;
  Point3 c = Point3::Zero();
  for (int i = 0; i < ibug::kCount; ++i) c += mask3d[i] / ibug::kCount;
  const Eigen::Matrix3d r =
      (Eigen::AngleAxisd(normal(rng, 0, 0.5 * o.rotation) * kDeg, Eigen::Vector3d::UnitZ()) *
       Eigen::AngleAxisd(normal(rng, 0, o.rotation) * kDeg, Eigen::Vector3d::UnitY()) *
       Eigen::AngleAxisd(normal(rng, 0, o.rotation) * kDeg, Eigen::Vector3d::UnitX()))
          .toRotationMatrix();
  const double eyes = ibug::outerEyeDistance(registered);
  const double s = 1.0 + normal(rng, 0, o.scale);
  const Point2 t(normal(rng, 0, o.shift * eyes), normal(rng, 0, o.shift * eyes));
  Points3 shape(mask3d.begin(), mask3d.begin() + ibug::kCount);
  if (o.lipClosure > 0) {
    const double u = uniform(rng, 0.0, o.lipClosure);
    for (const auto& [upper, lower] : ibug::kInnerLipPairs) {
      const Point3 mid = 0.5 * (shape[upper] + shape[lower]);
      shape[upper] = mid + (1 - u) * (shape[upper] - mid);
      shape[lower] = mid + (1 - u) * (shape[lower] - mid);
    }
  }
  // As an image: y down (the registration takes image points, like a tracked frame).
  Points2 image(ibug::kCount);
  for (int i = 0; i < ibug::kCount; ++i) {
    const Point3 q = r * (shape[i] - c) + c;
    const Point2 p = s * (q.head<2>() - c.head<2>()) + c.head<2>() + t;
    image[i] = flipImageY(Point2(p.x() + normal(rng, 0, o.noise * s * eyes),
                                 p.y() + normal(rng, 0, o.noise * s * eyes)));
  }
  return toReferenceFrame(image, registered);
}

}  // namespace persona
