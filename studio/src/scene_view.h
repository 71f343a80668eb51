#pragma once
// 3D view panel: VTK draws into a native child window (no VTK Qt module: it links Qt5).
// Shows the scan's surface coloured by photo RGB or depth, interior holes (red; cyan where
// preprocessing fills them), the 22 hand landmarks (yellow), the 68 landmarks (green;
// corrected ones magenta, the selected one white), the 16 contour points (blue) and the
// control mask as a wireframe. Mouse: left orbit, middle or Shift+left pan, wheel or right
// zoom; Ctrl+left click moves the selected point to the picked surface point.
#include <QImage>
#include <QWidget>
#include <memory>

class QAction;

namespace studio {

class ReviewSession;
struct PointRef;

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

  QAction* resetViewAction() const { return resetView_; }
  QAction* depthColourAction() const { return depth_; }

 public slots:
  void resetView();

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
};

}  // namespace studio
