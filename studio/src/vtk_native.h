#pragma once
// VTK drawing into a Qt widget's native child window, without VTK's Qt module (it links Qt5;
// docs/platform.md): attach a render window and its interactor to the widget, and read a
// rendered frame back; and VtkNativeWindow, the native child window itself, which SceneView,
// MaskView and the Preview mode's AvatarView render into.
#include <QImage>
#include <QWidget>

class QMouseEvent;
class vtkInteractorObserver;
class vtkRenderWindow;
class vtkRenderWindowInteractor;

namespace studio {

// Binds 'window' to the native window of 'native' (WA_NativeWindow) at its size in device
// pixels and initialises 'interactor' on it (give the interactor its style first). False
// when the platform is not xcb: nothing can be drawn then.
bool attachVtkWindow(QWidget* native, vtkRenderWindow* window,
                     vtkRenderWindowInteractor* interactor);
// Renders 'window' now and returns the frame (top row first).
QImage grabVtkWindow(vtkRenderWindow* window);

// A native child window that VTK draws into: attached (attachVtkWindow, with 'style' set on
// the interactor first) when first shown or painted, rendered on paint, the VTK window and
// interactor resized with it, and mouse buttons (left, middle, right), moves and the wheel
// forwarded to the interactor at the pointer (device pixels, y up, Ctrl and Shift as VTK's
// modifier flags). A view refines it by overriding an event and calling the base.
class VtkNativeWindow : public QWidget {
 public:
  VtkNativeWindow(QWidget* parent, vtkRenderWindow* window, vtkRenderWindowInteractor* interactor,
                  vtkInteractorObserver* style);
  QPaintEngine* paintEngine() const override { return nullptr; }
  // Attaches on the first call; false when nothing can be drawn (not on xcb).
  bool ensureWindow();
  bool attached() const { return attached_; }

 protected:
  virtual void beforeAttach() {}
  // After a resize, in device pixels (the VTK window and interactor have followed).
  virtual void resized(int width, int height);
  // Forwards e's press or release as the VTK event of button 'as' (e's own by default).
  void forwardButton(QMouseEvent* e, bool press, Qt::MouseButton as = Qt::NoButton);
  void showEvent(QShowEvent* e) override;
  void paintEvent(QPaintEvent*) override;
  void resizeEvent(QResizeEvent* e) override;
  void mousePressEvent(QMouseEvent* e) override;
  void mouseReleaseEvent(QMouseEvent* e) override;
  void mouseMoveEvent(QMouseEvent* e) override;
  void wheelEvent(QWheelEvent* e) override;

 private:
  void position(QPointF at, Qt::KeyboardModifiers modifiers);
  vtkRenderWindow* window_;
  vtkRenderWindowInteractor* interactor_;
  vtkInteractorObserver* style_;
  bool attached_ = false;
};

}  // namespace studio
