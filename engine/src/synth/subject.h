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

}  // namespace persona::synth
