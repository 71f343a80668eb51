#include "subject.h"

#include <Eigen/Geometry>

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

}  // namespace persona::synth
