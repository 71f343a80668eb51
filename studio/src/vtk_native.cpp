#include "vtk_native.h"

#include <vtkImageData.h>
#include <vtkNew.h>
#include <vtkRenderWindow.h>
#include <vtkRenderWindowInteractor.h>
#include <vtkWindowToImageFilter.h>

#include <QGuiApplication>
#include <QWidget>
#include <algorithm>

namespace studio {

bool attachVtkWindow(QWidget* native, vtkRenderWindow* window,
                     vtkRenderWindowInteractor* interactor) {
  auto* x11 = qGuiApp->nativeInterface<QNativeInterface::QX11Application>();
  if (!x11) return false;
  window->SetDisplayId(x11->display());
  window->SetWindowId(reinterpret_cast<void*>(native->winId()));
  const qreal r = native->devicePixelRatioF();
  const int w = static_cast<int>(native->width() * r), h = static_cast<int>(native->height() * r);
  window->SetSize(w, h);
  interactor->SetRenderWindow(window);
  interactor->Initialize();
  interactor->SetSize(w, h);
  return true;
}

QImage grabVtkWindow(vtkRenderWindow* window) {
  window->Render();
  vtkNew<vtkWindowToImageFilter> grab;
  grab->SetInput(window);
  grab->SetInputBufferTypeToRGB();
  grab->ReadFrontBufferOff();
  grab->ShouldRerenderOn();
  grab->Update();
  vtkImageData* img = grab->GetOutput();
  int dims[3];
  img->GetDimensions(dims);
  QImage out(dims[0], dims[1], QImage::Format_RGB888);
  const auto* src = static_cast<const unsigned char*>(img->GetScalarPointer());
  for (int row = 0; row < dims[1]; ++row)  // VTK rows go bottom-up
    std::copy_n(src + static_cast<std::size_t>(dims[1] - 1 - row) * dims[0] * 3, dims[0] * 3,
                out.scanLine(row));
  return out;
}

}  // namespace studio
