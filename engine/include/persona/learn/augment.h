#pragma once
// Training-data augmentation for what video adds to a scan's points (docs/method.md,
// "Augmentation"): a small head rotation re-projected through the scan's own 3D points, a
// scale and position jitter, and tracker noise, after which the points are registered back
// on the six stable points the way a video frame is (registerToReference), so that what
// survives is what classification sees at run time: the rotation's perspective-free
// foreshortening, and noise moving the stable points and with them every other point.
#include <cstdint>

#include "persona/core/landmarks.h"
#include "persona/core/random.h"

namespace persona {

struct AugmentOptions {
  int copies = 0;         // augmented copies per training scan (0: no augmentation)
  double rotation = 4.0;  // degrees, sd of yaw and pitch (roll 0.5 of it)
  double scale = 0.05;    // sd of the relative scale jitter
  double shift = 0.03;    // sd of the position jitter, fraction of the outer-eye distance
  // sd per coordinate of the tracker noise, fraction of the outer-eye-corner distance: the
  // frame-to-frame jitter of face-api on a still video (README, "Scan databases from a
  // tracker").
  double noise = 0.0042;
  // Trackers' habit of inner lips that stay near closed on an open mouth: each copy's inner-lip
  // gaps (ibug::kInnerLipPairs) shrink by a fraction drawn uniformly from [0, lipClosure]
  // (0: none).
  double lipClosure = 0.0;
  // The largest values check() accepts (the studio's fields take their ranges from them).
  static constexpr int kMaxCopies = 50;
  static constexpr double kMaxRotation = 30.0, kMaxNoise = 0.2, kMaxLipClosure = 1.0;
  void check() const;  // InvalidArgument naming the option
};

// One augmented copy of a scan: `mask3d` holds at least the 68 iBUG points in 3D (mask
// frame, mm, y up), `registered` their x, y as training uses them. Returns 68 points in the
// mask frame.
Points2 augmentPoints(const Points3& mask3d, const Points2& registered, const AugmentOptions& o,
                      Rng& rng);

}  // namespace persona
