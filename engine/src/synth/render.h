#pragma once
// Renders a rigged face into the scanner's depth grid and the camera's photo.
#include <memory>

#include "face_rig.h"
#include "persona/core/image.h"
#include "persona/geometry/raster.h"
#include "persona/scan/bosphorus.h"

namespace persona::synth {

struct RenderSettings {
  double cellSize = 0.85;
  int imageWidth = 480, imageHeight = 600;
  double dropoutRate = 0.002;
  double depthNoise = 0.0;         // mm (SynthOptions::depthNoise)
  bool holesOutsidePhoto = false;  // cells the camera does not see are not scanned
};

// A subject's face sampled on a canonical vertex grid, reused for all its scans.
class SubjectModel {
 public:
  explicit SubjectModel(const Identity& identity);
  const FaceRig& rig() const { return rig_; }

  using Camera = OrthoCamera;
  struct Pose {
    Eigen::Matrix3d head = Eigen::Matrix3d::Identity();  // rigid head rotation (YR scans)
    Eigen::Vector3d pivot = Eigen::Vector3d::Zero();     // ...about this point
    Eigen::Vector3d apply(const Eigen::Vector3d& q) const { return head * (q - pivot) + pivot; }
    bool occludeEye = false;  // O_EYE scans
  };

  // Deformed, posed scan-frame position of canonical (x, y).
  Eigen::Vector3d pose(const Activation& act, const Pose& pose, double x, double y) const;
  void render(const Activation& act, const Pose& pose, const Camera& camera,
              const RenderSettings& settings, Rng& rng, BntGrid& grid, RgbImage& image) const;
  // The photo alone (no depth grid, no scanner artefacts: draws nothing random).
  void renderPhoto(const Activation& act, const Pose& pose, const Camera& camera, int width,
                   int height, RgbImage& image) const;

 private:
  // grid == nullptr: the photo only (rng is then not used).
  void draw(const Activation& act, const Pose& pose, const Camera& camera,
            const RenderSettings& settings, Rng* rng, BntGrid* grid, RgbImage& image) const;
  FaceRig rig_;
  int nx_ = 0, ny_ = 0;
  double x0_ = -96.0, y1_ = 108.0, step_ = 1.0;
  std::vector<char> valid_;
  std::vector<float> z0_, lower_;
  std::vector<Eigen::Vector3f> albedo_;
  std::vector<char> eye_, seam_;
};

}  // namespace persona::synth
