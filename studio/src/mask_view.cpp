#include "mask_view.h"

#include <vtkActor.h>
#include <vtkCamera.h>
#include <vtkCellArray.h>
#include <vtkCommand.h>
#include <vtkGenericRenderWindowInteractor.h>
#include <vtkInteractorStyleTrackballCamera.h>
#include <vtkNew.h>
#include <vtkPoints.h>
#include <vtkPolyData.h>
#include <vtkPolyDataMapper.h>
#include <vtkProperty.h>
#include <vtkRenderWindow.h>
#include <vtkRenderer.h>
#include <vtkSmartPointer.h>

#include <QKeyEvent>
#include <QMouseEvent>
#include <QVBoxLayout>
#include <QWheelEvent>

#include "persona/mask/mask_topology.h"
#include "vtk_native.h"

namespace studio {

namespace {
vtkSmartPointer<vtkActor> makeActor(double r, double g, double b, bool wireframe) {
  auto actor = vtkSmartPointer<vtkActor>::New();
  vtkNew<vtkPolyDataMapper> mapper;
  mapper->ScalarVisibilityOff();
  actor->SetMapper(mapper);
  actor->GetProperty()->SetColor(r, g, b);
  actor->GetProperty()->LightingOff();
  if (wireframe) {
    actor->GetProperty()->SetRepresentationToWireframe();
    actor->GetProperty()->SetLineWidth(1.5f);
  } else {
    actor->GetProperty()->SetPointSize(7.0f);
    actor->GetProperty()->SetRenderPointsAsSpheres(true);
  }
  return actor;
}

// The standard mask's triangles over these vertices.
vtkSmartPointer<vtkPolyData> wireframe(const persona::Points3& v) {
  auto data = vtkSmartPointer<vtkPolyData>::New();
  vtkNew<vtkPoints> points;
  for (const auto& p : v) points->InsertNextPoint(p.x(), p.y(), p.z());
  vtkNew<vtkCellArray> cells;
  for (const auto& t : persona::MaskTopology::standard().triangles()) {
    if (t[0] >= static_cast<int>(v.size()) || t[1] >= static_cast<int>(v.size()) ||
        t[2] >= static_cast<int>(v.size()))
      continue;
    const vtkIdType ids[3] = {t[0], t[1], t[2]};
    cells->InsertNextCell(3, ids);
  }
  data->SetPoints(points);
  data->SetPolys(cells);
  return data;
}

vtkSmartPointer<vtkPolyData> vertices(const persona::Points3& v, const std::vector<int>& which) {
  auto data = vtkSmartPointer<vtkPolyData>::New();
  vtkNew<vtkPoints> points;
  vtkNew<vtkCellArray> verts;
  for (int i : which) {
    if (i < 0 || i >= static_cast<int>(v.size())) continue;
    const vtkIdType id = points->InsertNextPoint(v[static_cast<std::size_t>(i)].data());
    verts->InsertNextCell(1, &id);
  }
  data->SetPoints(points);
  data->SetVerts(verts);
  return data;
}

void setData(vtkActor* actor, vtkPolyData* data) {
  vtkPolyDataMapper::SafeDownCast(actor->GetMapper())->SetInputData(data);
}
}  // namespace

struct MaskView::Impl {
  vtkNew<vtkRenderer> renderer;
  vtkSmartPointer<vtkRenderWindow> window = vtkSmartPointer<vtkRenderWindow>::New();
  vtkNew<vtkGenericRenderWindowInteractor> interactor;
  vtkNew<vtkInteractorStyleTrackballCamera> style;
  vtkSmartPointer<vtkActor> standard = makeActor(0.55, 0.58, 0.62, true),
                            mask = makeActor(1.0, 0.62, 0.18, true),
                            marked = makeActor(1.0, 0.85, 0.3, false);
  QWidget* widget = nullptr;
};

namespace {
// The native window VTK renders into (the recipe of docs/platform.md, as SceneView's).
class MaskWindow : public VtkNativeWindow {
 public:
  MaskWindow(MaskView::Impl& impl, MaskView* owner)
      : VtkNativeWindow(owner, impl.window, impl.interactor, impl.style), owner_(owner) {
    setObjectName(QStringLiteral("maskVtkWindow"));
    setFocusPolicy(Qt::StrongFocus);
  }

 protected:
  // Shift+left drag pans (as the middle button); every interaction renders at once.
  void mousePressEvent(QMouseEvent* e) override {
    setFocus();
    panning_ = e->button() == Qt::MiddleButton ||
               (e->button() == Qt::LeftButton && (e->modifiers() & Qt::ShiftModifier));
    forwardButton(e, true, panning_ ? Qt::MiddleButton : e->button());
    update();
  }
  void mouseReleaseEvent(QMouseEvent* e) override {
    forwardButton(e, false, panning_ ? Qt::MiddleButton : e->button());
    panning_ = false;
    update();
  }
  void mouseMoveEvent(QMouseEvent* e) override {
    VtkNativeWindow::mouseMoveEvent(e);
    update();
  }
  void wheelEvent(QWheelEvent* e) override {
    VtkNativeWindow::wheelEvent(e);
    update();
  }
  void keyPressEvent(QKeyEvent* e) override {
    if (e->key() == Qt::Key_R && e->modifiers() == Qt::NoModifier)
      owner_->resetView();
    else
      QWidget::keyPressEvent(e);
  }

 private:
  MaskView* owner_;
  bool panning_ = false;
};
}  // namespace

MaskView::MaskView(QWidget* parent) : QWidget(parent), impl_(std::make_unique<Impl>()) {
  setObjectName(QStringLiteral("maskView"));
  impl_->window->AddRenderer(impl_->renderer);
  impl_->window->SetMultiSamples(0);
  impl_->renderer->SetBackground(0.13, 0.14, 0.17);
  impl_->mask->SetPosition(0, 0, 0.05);  // in front of K0 where they coincide
  impl_->marked->SetPosition(0, 0, 0.1);
  for (auto* a : {impl_->standard.Get(), impl_->mask.Get(), impl_->marked.Get()})
    impl_->renderer->AddActor(a);
  setData(impl_->standard, wireframe(persona::MaskTopology::standard().neutral()));
  impl_->mask->SetVisibility(false);
  impl_->marked->SetVisibility(false);
  auto* w = new MaskWindow(*impl_, this);
  impl_->widget = w;
  auto* layout = new QVBoxLayout(this);
  layout->setContentsMargins(0, 0, 0, 0);
  layout->addWidget(w);
  resetView();
}

MaskView::~MaskView() = default;

QWidget* MaskView::renderWidget() const { return impl_->widget; }

void MaskView::setMask(const persona::Points3& mask, const std::vector<int>& marked) {
  hasMask_ = !mask.empty();
  if (hasMask_) {
    setData(impl_->mask, wireframe(mask));
    setData(impl_->marked, vertices(mask, marked));
  }
  impl_->mask->SetVisibility(hasMask_);
  impl_->marked->SetVisibility(hasMask_ && !marked.empty());
  impl_->widget->update();
}

void MaskView::resetView() {
  vtkCamera* cam = impl_->renderer->GetActiveCamera();
  double b[6];
  impl_->renderer->ComputeVisiblePropBounds(b);
  if (b[0] > b[1]) return;
  const double c[3] = {(b[0] + b[1]) / 2, (b[2] + b[3]) / 2, (b[4] + b[5]) / 2};
  cam->SetFocalPoint(c);
  cam->SetPosition(c[0], c[1], c[2] + 1.0);  // frontal
  cam->SetViewUp(0, 1, 0);
  impl_->renderer->ResetCamera();
  impl_->renderer->ResetCameraClippingRange();
  impl_->widget->update();
}

QImage MaskView::renderImage() {
  static_cast<MaskWindow*>(impl_->widget)->ensureWindow();
  if (!static_cast<MaskWindow*>(impl_->widget)->attached()) return {};
  return grabVtkWindow(impl_->window);
}

}  // namespace studio
