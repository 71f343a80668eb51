#pragma once
// Head pose of a video frame and registration in 3D (docs/method.md §4, "Head pose and 3D
// registration"; method limitation 2): the pose is found from the pose points (kPosePoints)
// against the standard mask K0, and a frame is brought to a frontal view by rotating K0 by
// that pose, before the one 2D similarity on the stable points to the model's reference
// (docs/architecture.md, "One registration convention").
#include <Eigen/Core>
#include <array>
#include <optional>

#include "persona/core/landmarks.h"

namespace persona {

// The points the head pose is fitted on: the nose bridge 27-30, the point under the nose 33
// and the inner eye corners 39 and 42. Not the six stable points of the registration: their
// upper-lip middle 51 moves with the lip actions (up to 9 mm on the generator's subjects) and
// the nostril wings 31 and 35 with AU 9 (5 mm), which the fit read as the head pitching, by
// up to 12° in an upper-lip raise (AU 10). Of these only the nose tip and the point under it
// move more than 0.7 mm (2.8 mm, up, with AU 9), which the fit takes mostly as a shift (0.7°
// of pitch in tests/engine/test_pose.cpp; docs/method.md, departure 25).
inline constexpr std::array<int, 7> kPosePoints = {27, 28, 29, 30, 33, 39, 42};

// Rotation and translation of the head in the camera, in OpenCV's camera axes (x right,
// y down, z away from the camera) for a head model in the same axes (K0 with y and z
// negated): camera = rotation · head + translation. A frontal, upright face has the
// identity rotation. This is the convention of OpenFace's pose_R* (Euler x-y-z) and of the
// track file's "pose" field.
struct HeadRotation {
  Eigen::Matrix3d camera_from_head = Eigen::Matrix3d::Identity();
  Eigen::Vector3d translation = Eigen::Vector3d::Zero();  // mm (K0's scale), camera frame
  double rms = 0.0;  // reprojection RMS on the pose points, pixels (estimated poses)
  // Euler angles as the track file stores them: rotation = Rx(a) · Ry(b) · Rz(c), radians.
  Eigen::Vector3d eulerXYZ() const;
  static HeadRotation fromEulerXYZ(const Eigen::Vector3d& angles,
                                   const Eigen::Vector3d& translation = Eigen::Vector3d::Zero());
  // Yaw (about the camera's vertical axis), pitch (about x) and roll (about z) in degrees,
  // for reports: the x-y-z Euler angles b, a, c.
  Eigen::Vector3d yawPitchRollDegrees() const;
};

// The pinhole camera assumed for a video frame of this size: focal length = the larger
// side in pixels (about 53° of horizontal view on a landscape frame), principal point at
// the centre. Sizes of 0 (a track that does not know its video) fall back to a frame three
// times the points' bounding box, centred on them.
struct PinholeCamera {
  double focal = 1.0, cx = 0.0, cy = 0.0;
  static PinholeCamera forImage(int width, int height, const Points2& points);
};

// How the head pose is fitted to the pose points.
enum class PoseFit {
  // Scaled orthographic camera, closed form: the affine map of K0's pose-point vertices onto
  // the points by least squares, made a scaled rotation by its SVD. Needs no focal length; exact on
  // the generator's (orthographic) renders, and on video off by about the face's depth over
  // its distance from the camera (a few percent at arm's length). The default.
  Orthographic,
  // OpenCV's solvePnP (SQPnP, or iterative Levenberg-Marquardt from 'previous') with the
  // pinhole camera: right when the camera's focal length is known, biased when it is only
  // guessed from the image size.
  Perspective,
};

// Head pose of 68 iBUG image points (pixels, y down) on the pose points against K0's
// vertices. The orthographic fit's translation is the perspective one a camera of 'camera's
// focal length would see for the fitted scale. nullopt when the points are too few, not
// finite, degenerate, or the solver fails. 'head': the face's own 68 points in 3D (mask frame,
// e.g. a shape recovered from head motion, shape_from_motion.h) in place of K0's vertices;
// InvalidArgument when it has fewer than 68 points (frontalize() too).
std::optional<HeadRotation> estimateHeadPose(const Points2& imagePoints,
                                             const PinholeCamera& camera,
                                             const HeadRotation* previous = nullptr,
                                             PoseFit fit = PoseFit::Orthographic,
                                             const Points3* head = nullptr);

// The frame's 68 points seen frontally, y up, in K0's millimetres up to a 2D similarity:
// each point's depth is taken from K0 rotated by the pose, the point is lifted to 3D under a
// scaled orthographic camera fitted on the stable points, and rotated back by the inverse
// pose. With the identity rotation this is exactly the y flip followed by a similarity,
// so that registerToReference() on the result equals the 2D registration. 'head' as for
// estimateHeadPose(): the depths come from it instead of K0.
Points2 frontalize(const Points2& imagePoints, const HeadRotation& pose,
                   const Points3* head = nullptr);

// All points of a frame in the mask frame, registered in 3D: frontalize() by the pose, then
// the 2D similarity on the stable points to 'reference' (the model's reference). DataError as
// registerToReference() for fewer than 68 points or coinciding stable points.
Points2 toReferenceFrame3D(const Points2& imagePoints, const HeadRotation& pose,
                           const Points2& reference, const Points3* head = nullptr);

}  // namespace persona
