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
  double noise = 0.3;      // mm, per coordinate
  double magnitude = 2.5;  // mm, typical displacement of a point moved by a class
  // When set, maskRegistered holds the standard mask's 95 vertices instead of the 68 points:
  // x, y of the derived ones by the mask's derivation rules, and a depth: each iBUG point
  // moved by the class goes back by depthFactor × its displacement's length (0 for neutral
  // scans), derived vertices by their x rule over those depths. Training then stores depth
  // samples with non-zero Δz, as from a scan database.
  bool fullMask = false;
  double depthFactor = 0.8;
};

// One accepted ScanResult per class and subject (neutral: neutralReplicas of them), with id,
// className, maskRegistered (68 points, z = 0; or 95 vertices with fullMask), mask =
// maskRegistered and landmarks = its first 68 points (the scan frame is the mask frame) set.
std::vector<ScanResult> syntheticLandmarkResults(const SyntheticLandmarkOptions& options);

// A subject's results in their order, its first neutral scan moved first: the frames of a
// synthetic "video" of that subject (tests and benchmarks of the Persona stage).
std::vector<const ScanResult*> subjectScansNeutralFirst(const std::vector<ScanResult>& results,
                                                        int subject);

}  // namespace persona
