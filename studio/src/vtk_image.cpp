#include "vtk_image.h"

#include <vtkImageData.h>
#include <vtkNew.h>
#include <vtkRenderWindow.h>
#include <vtkWindowToImageFilter.h>

#include <algorithm>

namespace studio {

QImage grabRenderWindow(vtkRenderWindow* window) {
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
