#pragma once
// A VTK render window's frame as a QImage (rendered now, back buffer, rows top-down), for the
// studio's 3D panes (SceneView, MaskView) and their tests' screenshots.
#include <QImage>

class vtkRenderWindow;

namespace studio {

QImage grabRenderWindow(vtkRenderWindow* window);

}  // namespace studio
