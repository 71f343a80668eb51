#pragma once
// 3D view panel: VTK draws into a native child window (no VTK Qt module: it links Qt5).
// Shows the scan's surface coloured by photo RGB or depth, interior holes (red; cyan where
// preprocessing fills them), the 22 hand landmarks (yellow), the 68 landmarks (green;
// corrected ones magenta, the selected one white), the 16 contour points (blue) and the
// control mask as a wireframe, with orientation axes in the corner (x red, y green, z blue)
// and, when coloured by depth, the depth scale beside it. Mouse: left orbit, middle or
// Shift+left pan, wheel or right zoom; a left click without dragging selects the landmark or
// contour point under the pointer, hovering one names it; Ctrl+left click moves the selected
// point to the picked surface point. Keys: r reset, 8/5/0/4/6/2 standard views.
#include <QImage>
#include <QWidget>
#include <array>
#include <memory>
#include <optional>

#include "point_ref.h"

class QAction;
class QSpinBox;

namespace studio {

class ReviewSession;
class DepthBar;

class SceneView : public QWidget {
  Q_OBJECT
 public:
  explicit SceneView(ReviewSession* session, QWidget* parent = nullptr);
  ~SceneView() override;

  // The widget VTK renders into (for events and screenshots).
  QWidget* renderWidget() const;
  // Renders now and returns the frame (blank image when nothing can be rendered).
  QImage renderImage();
  int cloudPointCount() const;
  int holeCount() const;
  // Ctrl+click behaviour at a position of renderWidget(): moves the selected point.
  bool pickAt(QPoint pos);

  // The landmark or contour point drawn within 10 pixels of 'pos' (renderWidget()), the
  // nearest; where a point is drawn (nullopt when hidden or behind the camera).
  std::optional<PointRef> pointAt(QPoint pos);
  std::optional<QPoint> pointPosition(PointRef p);
  // A click without a drag: selects the point under 'pos'; false when there is none.
  bool selectAt(QPoint pos);
  // Hovering: the label of the point under 'pos' (shown as a tooltip), empty if none.
  QString hoverAt(QPoint pos);
  QString hoverText() const { return hover_; }

  enum class StandardView { Front, Back, Top, Bottom, Left, Right };
  // The direction from the focal point to the camera, unit length.
  std::array<double, 3> viewDirection() const;
  double cameraDistance() const;

  QAction* resetViewAction() const { return resetView_; }
  QAction* depthColourAction() const { return depth_; }
  QAction* axesAction() const { return axes_; }
  QList<QAction*> standardViewActions() const { return views_; }
  QSpinBox* pointSizeBox() const { return pointSize_; }
  DepthBar* depthBar() const { return depthBar_; }
  // Size of the surface's points in pixels (the box's value, or automatic when it is 0).
  double surfacePointSize() const;

 public slots:
  void resetView();
  void setStandardView(studio::SceneView::StandardView v);
  // Centres the camera on the selected point and moves in to a quarter of the distance.
  void zoomToSelection();

 private:
  void rebuildScan();
  void rebuildPoints();
  void rebuildSelection();

 public:
  struct Impl;

 private:
  ReviewSession* session_;
  std::unique_ptr<Impl> impl_;
  QAction* resetView_;
  QAction* depth_;
  QAction* holes_;
  QAction* mask_;
  QAction* axes_;
  QList<QAction*> views_;
  QSpinBox* pointSize_;
  DepthBar* depthBar_;
  QString hover_;
};

}  // namespace studio
