#include "vtk_native.h"

#include <vtkCommand.h>
#include <vtkImageData.h>
#include <vtkInteractorObserver.h>
#include <vtkNew.h>
#include <vtkRenderWindow.h>
#include <vtkRenderWindowInteractor.h>
#include <vtkWindowToImageFilter.h>

#include <QGuiApplication>
#include <QMouseEvent>
#include <QWheelEvent>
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

VtkNativeWindow::VtkNativeWindow(QWidget* parent, vtkRenderWindow* window,
                                 vtkRenderWindowInteractor* interactor,
                                 vtkInteractorObserver* style)
    : QWidget(parent), window_(window), interactor_(interactor), style_(style) {
  setAttribute(Qt::WA_NativeWindow);
  setAttribute(Qt::WA_PaintOnScreen);
  setAttribute(Qt::WA_NoSystemBackground);
  setAttribute(Qt::WA_OpaquePaintEvent);
  setMinimumSize(160, 160);
}

bool VtkNativeWindow::ensureWindow() {
  if (attached_) return true;
  interactor_->SetInteractorStyle(style_);
  beforeAttach();
  attached_ = attachVtkWindow(this, window_, interactor_);
  return attached_;
}

void VtkNativeWindow::resized(int, int) {}

void VtkNativeWindow::showEvent(QShowEvent* e) {
  QWidget::showEvent(e);
  ensureWindow();
}

void VtkNativeWindow::paintEvent(QPaintEvent*) {
  if (ensureWindow()) window_->Render();
}

void VtkNativeWindow::resizeEvent(QResizeEvent* e) {
  QWidget::resizeEvent(e);
  const qreal r = devicePixelRatioF();
  const int w = static_cast<int>(width() * r), h = static_cast<int>(height() * r);
  window_->SetSize(w, h);
  if (attached_) interactor_->SetSize(w, h);
  resized(w, h);
  update();
}

void VtkNativeWindow::position(QPointF at, Qt::KeyboardModifiers modifiers) {
  const qreal r = devicePixelRatioF();
  interactor_->SetEventInformationFlipY(static_cast<int>(at.x() * r), static_cast<int>(at.y() * r),
                                        (modifiers & Qt::ControlModifier) ? 1 : 0,
                                        (modifiers & Qt::ShiftModifier) ? 1 : 0);
}

void VtkNativeWindow::forwardButton(QMouseEvent* e, bool press, Qt::MouseButton as) {
  if (!attached_) return;
  unsigned long event = 0;
  switch (as == Qt::NoButton ? e->button() : as) {
    case Qt::LeftButton:
      event = press ? vtkCommand::LeftButtonPressEvent : vtkCommand::LeftButtonReleaseEvent;
      break;
    case Qt::MiddleButton:
      event = press ? vtkCommand::MiddleButtonPressEvent : vtkCommand::MiddleButtonReleaseEvent;
      break;
    case Qt::RightButton:
      event = press ? vtkCommand::RightButtonPressEvent : vtkCommand::RightButtonReleaseEvent;
      break;
    default:
      return;
  }
  position(e->position(), e->modifiers());
  interactor_->InvokeEvent(event, e);
}

void VtkNativeWindow::mousePressEvent(QMouseEvent* e) { forwardButton(e, true); }
void VtkNativeWindow::mouseReleaseEvent(QMouseEvent* e) { forwardButton(e, false); }

void VtkNativeWindow::mouseMoveEvent(QMouseEvent* e) {
  if (!attached_) return;
  position(e->position(), e->modifiers());
  interactor_->InvokeEvent(vtkCommand::MouseMoveEvent, e);
}

void VtkNativeWindow::wheelEvent(QWheelEvent* e) {
  if (!attached_) return;
  position(e->position(), e->modifiers());
  interactor_->InvokeEvent(e->angleDelta().y() > 0 ? vtkCommand::MouseWheelForwardEvent
                                                   : vtkCommand::MouseWheelBackwardEvent,
                           e);
}

}  // namespace studio
