#pragma once
// Parametric landmark data with known classes, for tests and benchmarks of the learning
// stage without a scan database: every subject is the mean face of the synthetic scan
// generator (ibug::meanFace(), taken as mask-frame mm) with its own scale and shape,
// performing each class of the class table as a class-specific displacement of the
// points of the regions the class acts on, with a subject-specific intensity and
// per-scan Gaussian noise. The class patterns are fixed (independent of the seed); the
// subjects and the noise come from the seed.
#include <cstdint>
#include <vector>

#include "persona/prep/scan_result.h"

namespace persona {

struct SyntheticLandmarkOptions {
  int subjects = 20;
  std::uint64_t seed = 1;
  int neutralReplicas = 2;
  double noise = 0.3;       // mm, per coordinate
  double magnitude = 2.5;   // mm, typical displacement of a point moved by a class
};

// One accepted ScanResult per class and subject (neutral: neutralReplicas of them), with id,
// className, maskRegistered (68 points, z = 0), and mask = landmarks = maskRegistered
// (the scan frame is the mask frame) set.
std::vector<ScanResult> syntheticLandmarkResults(const SyntheticLandmarkOptions& options);

}  // namespace persona
