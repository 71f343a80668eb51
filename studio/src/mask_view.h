#pragma once
// 3D view of one Persona mask over the standard mask K0 (both as wireframes of the standard
// mask's triangles; K0 grey, the mask orange, its component's vertices as points). VTK draws
// into a native child window as in SceneView (no VTK Qt module). Left drag orbits, Shift or
// middle drag pans, wheel zooms; r resets the camera.
#include <QImage>
#include <QWidget>
#include <memory>
#include <vector>

#include "persona/core/landmarks.h"

namespace studio {

class MaskView : public QWidget {
  Q_OBJECT
 public:
  explicit MaskView(QWidget* parent = nullptr);
  ~MaskView() override;

  // The mask (95 vertices, K0 frame) and the vertices to mark (its component's); empty: K0 only.
  void setMask(const persona::Points3& mask, const std::vector<int>& marked);
  bool hasMask() const { return hasMask_; }
  QWidget* renderWidget() const;
  // Renders now; blank when nothing can be rendered (no X display).
  QImage renderImage();

 public slots:
  void resetView();

 public:
  struct Impl;

 private:
  std::unique_ptr<Impl> impl_;
  bool hasMask_ = false;
};

}  // namespace studio
