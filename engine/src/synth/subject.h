#pragma once
// What the generator draws for a subject and for one shot of it, shared by the scan
// database and the synthetic performances so that both show the same person the same way.
#include <cstdint>

#include "render.h"

namespace persona::synth {

// The subject's identity: its own stream of the database seed, so that subject N of a
// performance is subject N of `persona synth --seed S`.
Identity subjectIdentity(std::uint64_t seed, int subject);

// A rigid head rotation about the neck (behind the face), from yaw (about y), pitch
// (about x) and roll (about z) in degrees.
SubjectModel::Pose headPose(double yawDeg, double pitchDeg, double rollDeg);

// The photo camera: near-frontal with a little random rotation, scale and offset.
SubjectModel::Camera sampleCamera(int imageWidth, int imageHeight, Rng& rng);
// The same camera framed as tight as a Bosphorus photo, cropped to the face: 132 mm of a
// unit-scale face across (×faceScale, ±5 %), so the cheeks are cut at |x| ≈ 66·faceScale mm,
// and from the forehead (≈ +80 mm) to just below the chin.
SubjectModel::Camera sampleBosphorusCamera(int imageWidth, int imageHeight, double faceScale,
                                           Rng& rng);
// How far inside the photo's sides a Bosphorus crop keeps the outer brow ends, in mm.
inline constexpr double kBrowInsideMm = 4.0;
// A real Bosphorus photo keeps the brows: its annotators mark both outer brow ends on every
// scan, on the photo and on the scanned surface. Moves the crop sideways, and widens it about
// its principal point when they do not fit, so that the outer brow ends a and b (posed, scan
// frame) lie at least kBrowInsideMm inside both sides; a crop that keeps them is unchanged.
void keepBrowsInside(SubjectModel::Camera& camera, const Eigen::Vector3d& a,
                     const Eigen::Vector3d& b, int imageWidth);

}  // namespace persona::synth
