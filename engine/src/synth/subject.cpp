#include "subject.h"

#include <Eigen/Geometry>
#include <algorithm>
#include <tuple>
#include <utility>

namespace persona::synth {

namespace {
Eigen::Matrix3d rotation(double yawDeg, double pitchDeg, double rollDeg) {
  const double k = 3.14159265358979323846 / 180.0;
  return (Eigen::AngleAxisd(rollDeg * k, Eigen::Vector3d::UnitZ()) *
          Eigen::AngleAxisd(yawDeg * k, Eigen::Vector3d::UnitY()) *
          Eigen::AngleAxisd(pitchDeg * k, Eigen::Vector3d::UnitX()))
      .toRotationMatrix();
}
}  // namespace

Identity subjectIdentity(std::uint64_t seed, int subject) {
  Rng rng(deriveSeed(seed, {static_cast<std::uint64_t>(subject), 0x1D}));
  return sampleIdentity(rng);
}

SubjectModel::Pose headPose(double yawDeg, double pitchDeg, double rollDeg) {
  SubjectModel::Pose pose;
  pose.head = rotation(yawDeg, pitchDeg, rollDeg);
  pose.pivot = Eigen::Vector3d(0.0, -20.0, -100.0);  // the neck, behind the face
  return pose;
}

SubjectModel::Camera sampleCamera(int imageWidth, int imageHeight, Rng& rng) {
  SubjectModel::Camera camera;
  camera.rotation = rotation(normal(rng, 0, 1.0), normal(rng, 0, 1.0), normal(rng, 0, 1.5));
  camera.pixelsPerMm = 2.35 * imageWidth / 480.0 * uniform(rng, 0.95, 1.05);
  camera.principal =
      Eigen::Vector2d(imageWidth * 0.5 + normal(rng, 0, 6), imageHeight * 0.45 + normal(rng, 0, 5));
  return camera;
}

SubjectModel::Camera sampleBosphorusCamera(int imageWidth, int imageHeight, double faceScale,
                                           Rng& rng) {
  SubjectModel::Camera camera;
  camera.rotation = rotation(normal(rng, 0, 1.0), normal(rng, 0, 1.0), normal(rng, 0, 1.5));
  // The photo is cropped to the face, as the real ones are: 132 mm of a unit-scale face.
  camera.pixelsPerMm = imageWidth / (132.0 * faceScale) * uniform(rng, 0.95, 1.05);
  camera.principal =
      Eigen::Vector2d(imageWidth * 0.5 + normal(rng, 0, 4), imageHeight * 0.49 + normal(rng, 0, 4));
  return camera;
}

void keepBrowsInside(SubjectModel::Camera& camera, const Eigen::Vector3d& a,
                     const Eigen::Vector3d& b, int imageWidth) {
  auto sides = [&] {
    const double xa = camera.project(a).x(), xb = camera.project(b).x();
    return std::pair(std::min(xa, xb), std::max(xa, xb));
  };
  auto [left, right] = sides();
  const double span = right - left, room = imageWidth - 2 * kBrowInsideMm * camera.pixelsPerMm;
  if (span > room) {
    // Projection is linear about the principal point: widening by f shrinks the span by f,
    // and the margin in pixels with it, so f solves f·span = width − 2·margin·f·ppm.
    camera.pixelsPerMm *= imageWidth / (span + 2 * kBrowInsideMm * camera.pixelsPerMm);
    std::tie(left, right) = sides();
  }
  const double margin = kBrowInsideMm * camera.pixelsPerMm;
  if (left < margin)
    camera.principal.x() += margin - left;
  else if (right > imageWidth - margin)
    camera.principal.x() -= right - (imageWidth - margin);
}

}  // namespace persona::synth
