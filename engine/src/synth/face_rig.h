#pragma once
// A subject's parametric face: identity, neutral surface, canonical landmarks, colours,
// and the FACS displacement fields. Internal to the generator.
#include <Eigen/Core>
#include <array>
#include <optional>
#include <vector>

#include "persona/core/landmarks.h"
#include "persona/core/random.h"

namespace persona::synth {

// Action units the rig can perform (FACS numbers).
enum class AU : int {
  AU1,
  AU2,
  AU4,
  AU5,
  AU6,
  AU7,
  AU9,
  AU10,
  AU12,
  AU14,
  AU15,
  AU16,
  AU17,
  AU18,
  AU20,
  AU22,
  AU23,
  AU24,
  AU25,
  AU26,
  AU27,
  AU28,
  AU34,
  AU43,
  AU44,
  Count
};
inline constexpr int kAUCount = static_cast<int>(AU::Count);
int facsNumber(AU a);
// The rig's AU with this FACS number, or nullopt.
std::optional<AU> auFromFacs(int number);

// Intensities per AU and side (0: subject's right, x < 0; 1: subject's left, x > 0).
using Activation = std::array<std::array<double, 2>, kAUCount>;

struct Identity {
  double scale = 1.0;
  double depth = 70.0;  // depth of the head dome (mm)
  double eyeSpacing = 1.0, eyeHeight = 0.0, eyeSize = 1.0, eyeOpen = 1.0;
  double browRaise = 0.0, browArch = 1.0, browMobility = 1.0;
  double noseLength = 0.0, noseWidth = 1.0, noseProtrusion = 20.0;
  double mouthHeight = 0.0, mouthWidth = 1.0, upperLip = 1.0, lowerLip = 1.0;
  double jawWidth = 1.0, chinHeight = 0.0;
  Eigen::Vector3d skin{0.8, 0.62, 0.52}, lips{0.72, 0.36, 0.36}, brows{0.22, 0.16, 0.12},
      iris{0.3, 0.22, 0.15};
  // Performance style: per AU, multipliers of its main motion components.
  std::array<Eigen::Vector3d, kAUCount> style;
  std::array<double, kAUCount> strength;  // how strongly this subject performs each AU
  double asymmetry = 0.0;                 // > 0: left side stronger
};

Identity sampleIdentity(Rng& rng);

class FaceRig {
 public:
  explicit FaceRig(const Identity& id);

  const Identity& identity() const { return id_; }
  // Neutral surface height (scan frame; nose tip ≈ 0) and whether (x, y) is on the head.
  double neutralZ(double x, double y) const;
  bool onHead(double x, double y) const;
  // (x, y) on the head's outline ellipse: 0 at its centre, 1 on the outline.
  double headRadius2(double x, double y) const;
  // Displacement at canonical (x, y) for AU a at intensity 1 on the given side.
  Eigen::Vector3d field(AU a, int side, double x, double y) const;
  Eigen::Vector3d displacement(const Activation& act, double x, double y) const;
  // Albedo at canonical (x, y).
  Eigen::Vector3f albedo(double x, double y) const;
  // Lower-face indicator: 1 below the lip seam, 0 above (smooth outside the corners).
  double lowerFace(double x, double y) const;
  bool betweenMouthCorners(double x) const;
  // Inside an eye opening (canonical).
  bool inEye(double x, double y) const;

  const Points2& ibug() const { return ibug_; }  // canonical 68 (x, y)
  // Canonical 22 Bosphorus landmarks (x, y).
  const Points2& bosphorus() const { return bosphorus_; }

 private:
  struct Eye {
    double xi, xo, yi, yo, hu, hl;  // corners (inner/outer x and y), upper/lower lid height
    double t(double x) const { return (x - xi) / (xo - xi); }
    double yMid(double x) const { return yi + (yo - yi) * t(x); }
  };
  double seamY(double x) const;
  double eyeLid(const Eye& e, double x, double y, double upperAmount, double lowerAmount) const;
  double browWeight(int side, double x, double y, double innerness) const;
  // field() by face region, at one point's shared terms (face_rig.cpp).
  struct FieldPoint;
  Eigen::Vector3d upperFaceField(AU a, const FieldPoint& f) const;
  Eigen::Vector3d mouthField(AU a, const FieldPoint& f) const;
  Eigen::Vector3d jawField(AU a, const FieldPoint& f) const;

  Identity id_;
  Points2 ibug_, bosphorus_, outerLips_;
  Eye eyes_[2];
  double mouthY_, mouthHalfWidth_, upperLipTop_, lowerLipBottom_, noseTipY_, noseBaseY_,
      noseBridgeY_, chinY_, browY_[2], zOffset_ = 0.0;
  std::vector<Eigen::Vector2d> jaw_;  // jaw polyline
};

}  // namespace persona::synth
