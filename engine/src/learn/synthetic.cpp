#include "persona/learn/synthetic.h"

#include <cmath>

#include "persona/core/classes.h"
#include "persona/core/landmarks.h"
#include "persona/core/random.h"

namespace persona {

namespace {
bool lowerPoint(int i) { return (i >= 48 && i <= 67) || (i >= 4 && i <= 12); }
bool upperPoint(int i) { return (i >= 17 && i <= 26) || (i >= 36 && i <= 47); }

// A fixed displacement field per class: a smooth part (affine in x, y around the region's
// centre) plus a per-point part, so classes differ in shape, not only in size.
Points2 classPattern(std::size_t classIndex, FaceRegion region, double magnitude) {
  Rng rng(deriveSeed(0x636c617373, {classIndex}));
  Points2 d(68, Point2::Zero());
  for (int part = 0; part < 2; ++part) {
    const bool lower = part == 0;
    if (region == FaceRegion::None || (lower && region == FaceRegion::Upper) ||
        (!lower && region == FaceRegion::Lower))
      continue;
    Eigen::Matrix2d a;
    a << normal(rng), normal(rng), normal(rng), normal(rng);
    const Point2 t(normal(rng), normal(rng));
    const Point2 centre = lower ? Point2(0, -38) : Point2(0, 40);
    for (int i = 0; i < 68; ++i) {
      if (lower ? !lowerPoint(i) : !upperPoint(i)) continue;
      const Point2 rel = (ibug::meanFace()[i] - centre) / 25.0;
      d[i] = magnitude * (0.6 * (a * rel + t) + 0.5 * Point2(normal(rng), normal(rng)));
    }
  }
  return d;
}
}  // namespace

std::vector<ScanResult> syntheticLandmarkResults(const SyntheticLandmarkOptions& o) {
  const auto& classes = expressionClasses();
  std::vector<Points2> patterns;
  for (std::size_t c = 0; c < classes.size(); ++c)
    patterns.push_back(classPattern(c, classes[c].region, o.magnitude));
  std::vector<ScanResult> out;
  for (int s = 1; s <= o.subjects; ++s) {
    Rng rng(deriveSeed(o.seed, {static_cast<std::uint64_t>(s)}));
    const double scale = 1.0 + 0.08 * (2 * uniform01(rng) - 1);
    Points2 face = ibug::meanFace();
    for (auto& p : face) p = scale * p + Point2(normal(rng, 0, 0.8), normal(rng, 0, 0.8));
    for (std::size_t c = 0; c < classes.size(); ++c) {
      const bool neutral = classes[c].category == Category::Neutral;
      const double intensity = 0.7 + 0.6 * uniform01(rng);
      const int replicas = neutral ? o.neutralReplicas : 1;
      for (int r = 0; r < replicas; ++r) {
        ScanResult res;
        res.id.subject = s;
        res.id.category = classes[c].category;
        res.id.code = classes[c].code;
        res.id.replica = r;
        res.className = classes[c].name;
        res.status = ScanStatus::Accepted;
        for (int i = 0; i < 68; ++i) {
          const Point2 p = face[i] + scale * intensity * patterns[c][i] +
                           Point2(normal(rng, 0, o.noise), normal(rng, 0, o.noise));
          res.maskRegistered.emplace_back(p.x(), p.y(), 0.0);
        }
        // The scan frame is the mask frame here: identity registration.
        res.mask = res.maskRegistered;
        res.landmarks = res.maskRegistered;
        out.push_back(std::move(res));
      }
    }
  }
  return out;
}

}  // namespace persona
