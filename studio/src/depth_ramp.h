#pragma once
// The colour ramp of "colour by depth" (blue → cyan → green → yellow → red over [0, 1]):
// the 3D view colours the surface with it and the depth bar draws its scale.
#include <algorithm>
#include <array>

namespace studio {

using Rgb = std::array<unsigned char, 3>;

inline Rgb depthRamp(double t) {
  t = std::clamp(t, 0.0, 1.0);
  const double r = std::clamp(std::min(4 * t - 1.5, -4 * t + 4.5), 0.0, 1.0);
  const double g = std::clamp(std::min(4 * t - 0.5, -4 * t + 3.5), 0.0, 1.0);
  const double b = std::clamp(std::min(4 * t + 0.5, -4 * t + 2.5), 0.0, 1.0);
  return {static_cast<unsigned char>(r * 255), static_cast<unsigned char>(g * 255),
          static_cast<unsigned char>(b * 255)};
}

}  // namespace studio
