#pragma once
// Drawing an avatar without a display, through the project's one software renderer
// (persona/geometry/raster.h): z-buffer, per-vertex colours, Lambert shading, an orthographic
// camera looking along the control mask's z axis and framed on the face.
#include <vector>

#include "persona/avatar/avatar.h"
#include "persona/core/image.h"
#include "persona/geometry/raster.h"

namespace persona::avatar {

// The camera that frames the bound face (the controls' extent and a margin) in a
// width × height image, looking at the face from the front of the mask frame.
OrthoCamera faceCamera(const Avatar& avatar, const Binding& binding, int width, int height);

class AvatarRenderer {
 public:
  AvatarRenderer(const Avatar& avatar, const OrthoCamera& camera, int width, int height);
  // Draws the avatar with the given vertex positions (e.g. Deformer::deform's result).
  void render(const Vertices& vertices, RgbImage& out);

 private:
  const Avatar& avatar_;
  OrthoCamera camera_;
  int width_, height_;
  Colours colours_;
  std::vector<double> depth_;
};

}  // namespace persona::avatar
