#pragma once
// VTK drawing into a Qt widget's native child window, without VTK's Qt module (it links Qt5;
// docs/platform.md): attach a render window and its interactor to the widget, and read a
// rendered frame back. SceneView and the Preview mode's AvatarView use it.
#include <QImage>

class QWidget;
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

}  // namespace studio
