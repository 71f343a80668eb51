#include "scene_view.h"

#include <vtkActor.h>
#include <vtkCamera.h>
#include <vtkCellArray.h>
#include <vtkCommand.h>
#include <vtkDelaunay2D.h>
#include <vtkGenericRenderWindowInteractor.h>
#include <vtkImageData.h>
#include <vtkInteractorStyleTrackballCamera.h>
#include <vtkNew.h>
#include <vtkPointData.h>
#include <vtkPointPicker.h>
#include <vtkPoints.h>
#include <vtkPolyData.h>
#include <vtkPolyDataMapper.h>
#include <vtkProperty.h>
#include <vtkRenderWindow.h>
#include <vtkRenderer.h>
#include <vtkSmartPointer.h>
#include <vtkUnsignedCharArray.h>
#include <vtkWindowToImageFilter.h>

#include <QAction>
#include <QGuiApplication>
#include <QLabel>
#include <QMouseEvent>
#include <QToolBar>
#include <QVBoxLayout>
#include <QWheelEvent>
#include <algorithm>
#include <array>
#include <cmath>

#include "review_session.h"

namespace studio {

namespace {

using Rgb = std::array<unsigned char, 3>;
constexpr Rgb kHand{250, 210, 40}, kLandmark{40, 220, 80}, kCorrected{230, 40, 220},
    kContour{60, 120, 255}, kHole{230, 30, 30}, kFilled{40, 230, 230}, kSelected{255, 255, 255};

// A vertex-only poly data of 'points' with one colour each.
vtkSmartPointer<vtkPolyData> pointCloud(const persona::Points3& pts,
                                        const std::vector<Rgb>& colors) {
  auto data = vtkSmartPointer<vtkPolyData>::New();
  vtkNew<vtkPoints> points;
  vtkNew<vtkCellArray> verts;
  vtkNew<vtkUnsignedCharArray> rgb;
  rgb->SetNumberOfComponents(3);
  rgb->SetName("rgb");
  points->Allocate(static_cast<vtkIdType>(pts.size()));
  for (std::size_t i = 0; i < pts.size(); ++i) {
    if (!pts[i].allFinite()) continue;
    const vtkIdType id = points->InsertNextPoint(pts[i].data());
    verts->InsertNextCell(1, &id);
    rgb->InsertNextTypedTuple(colors[std::min(i, colors.size() - 1)].data());
  }
  data->SetPoints(points);
  data->SetVerts(verts);
  data->GetPointData()->SetScalars(rgb);
  return data;
}

// Blue → cyan → green → yellow → red over [0, 1].
Rgb ramp(double t) {
  t = std::clamp(t, 0.0, 1.0);
  const double r = std::clamp(std::min(4 * t - 1.5, -4 * t + 4.5), 0.0, 1.0);
  const double g = std::clamp(std::min(4 * t - 0.5, -4 * t + 3.5), 0.0, 1.0);
  const double b = std::clamp(std::min(4 * t + 0.5, -4 * t + 2.5), 0.0, 1.0);
  return {static_cast<unsigned char>(r * 255), static_cast<unsigned char>(g * 255),
          static_cast<unsigned char>(b * 255)};
}

vtkSmartPointer<vtkActor> makeActor(double pointSize, bool spheres) {
  auto actor = vtkSmartPointer<vtkActor>::New();
  vtkNew<vtkPolyDataMapper> mapper;
  actor->SetMapper(mapper);
  actor->GetProperty()->SetPointSize(static_cast<float>(pointSize));
  actor->GetProperty()->SetRenderPointsAsSpheres(spheres);
  actor->GetProperty()->LightingOff();
  return actor;
}

void setData(vtkActor* actor, vtkPolyData* data) {
  vtkPolyDataMapper::SafeDownCast(actor->GetMapper())->SetInputData(data);
}

// The native window VTK renders into (the recipe of docs/platform.md).
class VtkWindow : public QWidget {
 public:
  VtkWindow(SceneView::Impl& impl, SceneView* owner);
  QPaintEngine* paintEngine() const override { return nullptr; }
  void ensureWindow();

 protected:
  void showEvent(QShowEvent* e) override;
  void paintEvent(QPaintEvent*) override;
  void resizeEvent(QResizeEvent* e) override;
  void mousePressEvent(QMouseEvent* e) override;
  void mouseReleaseEvent(QMouseEvent* e) override;
  void mouseMoveEvent(QMouseEvent* e) override;
  void wheelEvent(QWheelEvent* e) override;

 private:
  void forward(QMouseEvent* e, unsigned long event);
  SceneView::Impl& impl_;
  SceneView* owner_;
};

}  // namespace

struct SceneView::Impl {
  vtkNew<vtkRenderer> renderer;
  vtkSmartPointer<vtkRenderWindow> window = vtkSmartPointer<vtkRenderWindow>::New();
  vtkNew<vtkGenericRenderWindowInteractor> interactor;
  vtkNew<vtkInteractorStyleTrackballCamera> style;
  vtkNew<vtkPointPicker> picker;
  vtkSmartPointer<vtkActor> cloud = makeActor(2, false), holes = makeActor(3, false),
                            hand = makeActor(9, true), landmarks = makeActor(8, true),
                            contour = makeActor(8, true), selected = makeActor(14, true),
                            mask = makeActor(1, false);
  VtkWindow* widget = nullptr;
  bool initialised = false;
  bool depth = false;
  int cloudPoints = 0;
  int holeCount = 0;
  int gridRows = 0;
};

namespace {
// Points about as large as a grid cell appears in the reset view, so the surface reads as a
// surface at every grid density and window size.
void updatePointSize(SceneView::Impl& impl, int height) {
  const double size = std::round(0.9 * std::max(1, height) / std::max(1, impl.gridRows));
  impl.cloud->GetProperty()->SetPointSize(static_cast<float>(std::clamp(size, 2.0, 6.0)));
}
}  // namespace

namespace {

VtkWindow::VtkWindow(SceneView::Impl& impl, SceneView* owner)
    : QWidget(owner), impl_(impl), owner_(owner) {
  setObjectName(QStringLiteral("vtkWindow"));
  setAttribute(Qt::WA_NativeWindow);
  setAttribute(Qt::WA_PaintOnScreen);
  setAttribute(Qt::WA_NoSystemBackground);
  setAttribute(Qt::WA_OpaquePaintEvent);
  setFocusPolicy(Qt::StrongFocus);
  setMouseTracking(false);
  setMinimumSize(200, 200);
}

void VtkWindow::ensureWindow() {
  if (impl_.initialised) return;
  auto* x11 = qGuiApp->nativeInterface<QNativeInterface::QX11Application>();
  if (!x11) return;  // not on xcb: nothing can be drawn (reported by renderImage)
  impl_.window->SetDisplayId(x11->display());
  impl_.window->SetWindowId(reinterpret_cast<void*>(winId()));
  const qreal r = devicePixelRatioF();
  impl_.window->SetSize(static_cast<int>(width() * r), static_cast<int>(height() * r));
  impl_.interactor->SetRenderWindow(impl_.window);
  impl_.interactor->SetInteractorStyle(impl_.style);
  impl_.interactor->SetPicker(impl_.picker);
  impl_.interactor->Initialize();
  impl_.interactor->SetSize(static_cast<int>(width() * r), static_cast<int>(height() * r));
  impl_.initialised = true;
}

void VtkWindow::showEvent(QShowEvent* e) {
  QWidget::showEvent(e);
  ensureWindow();
}

void VtkWindow::paintEvent(QPaintEvent*) {
  ensureWindow();
  if (impl_.initialised) impl_.window->Render();
}

void VtkWindow::resizeEvent(QResizeEvent* e) {
  QWidget::resizeEvent(e);
  const qreal r = devicePixelRatioF();
  const int w = static_cast<int>(width() * r), h = static_cast<int>(height() * r);
  impl_.window->SetSize(w, h);
  if (impl_.initialised) impl_.interactor->SetSize(w, h);
  updatePointSize(impl_, h);
  update();
}

void VtkWindow::forward(QMouseEvent* e, unsigned long event) {
  if (!impl_.initialised) return;
  const qreal r = devicePixelRatioF();
  impl_.interactor->SetEventInformationFlipY(
      static_cast<int>(e->position().x() * r), static_cast<int>(e->position().y() * r),
      (e->modifiers() & Qt::ControlModifier) ? 1 : 0, (e->modifiers() & Qt::ShiftModifier) ? 1 : 0);
  impl_.interactor->InvokeEvent(event, e);
}

void VtkWindow::mousePressEvent(QMouseEvent* e) {
  setFocus();
  if (e->button() == Qt::LeftButton && (e->modifiers() & Qt::ControlModifier)) {
    owner_->pickAt(e->position().toPoint());
    return;
  }
  switch (e->button()) {
    case Qt::LeftButton:
      forward(e, vtkCommand::LeftButtonPressEvent);
      break;
    case Qt::MiddleButton:
      forward(e, vtkCommand::MiddleButtonPressEvent);
      break;
    case Qt::RightButton:
      forward(e, vtkCommand::RightButtonPressEvent);
      break;
    default:
      break;
  }
}

void VtkWindow::mouseReleaseEvent(QMouseEvent* e) {
  switch (e->button()) {
    case Qt::LeftButton:
      forward(e, vtkCommand::LeftButtonReleaseEvent);
      break;
    case Qt::MiddleButton:
      forward(e, vtkCommand::MiddleButtonReleaseEvent);
      break;
    case Qt::RightButton:
      forward(e, vtkCommand::RightButtonReleaseEvent);
      break;
    default:
      break;
  }
}

void VtkWindow::mouseMoveEvent(QMouseEvent* e) { forward(e, vtkCommand::MouseMoveEvent); }

void VtkWindow::wheelEvent(QWheelEvent* e) {
  if (!impl_.initialised) return;
  const qreal r = devicePixelRatioF();
  impl_.interactor->SetEventInformationFlipY(static_cast<int>(e->position().x() * r),
                                             static_cast<int>(e->position().y() * r));
  impl_.interactor->InvokeEvent(e->angleDelta().y() > 0 ? vtkCommand::MouseWheelForwardEvent
                                                        : vtkCommand::MouseWheelBackwardEvent,
                                e);
}

}  // namespace

SceneView::SceneView(ReviewSession* session, QWidget* parent)
    : QWidget(parent), session_(session), impl_(std::make_unique<Impl>()) {
  setObjectName(QStringLiteral("sceneView"));
  impl_->window->AddRenderer(impl_->renderer);
  impl_->window->SetMultiSamples(0);
  impl_->renderer->SetBackground(0.13, 0.14, 0.17);
  impl_->mask->GetProperty()->SetRepresentationToWireframe();
  impl_->mask->GetProperty()->SetColor(0.95, 0.95, 0.95);
  impl_->mask->GetProperty()->SetOpacity(0.8);
  impl_->mask->GetMapper()->ScalarVisibilityOff();
  impl_->mask->GetProperty()->SetLineWidth(1.5f);
  // Overlays sit slightly in front of the surface (towards the scanner) so the surface's
  // points do not hide them.
  for (auto* a : {impl_->mask.Get(), impl_->hand.Get(), impl_->landmarks.Get(),
                  impl_->contour.Get(), impl_->selected.Get()})
    a->SetPosition(0, 0, 1.5);
  for (auto* a : {impl_->cloud.Get(), impl_->holes.Get(), impl_->mask.Get(), impl_->hand.Get(),
                  impl_->landmarks.Get(), impl_->contour.Get(), impl_->selected.Get()}) {
    a->VisibilityOff();
    impl_->renderer->AddActor(a);
  }
  impl_->picker->SetTolerance(0.01);
  impl_->picker->PickFromListOn();
  impl_->picker->AddPickList(impl_->cloud);

  auto* bar = new QToolBar(this);
  bar->setIconSize(QSize(16, 16));
  resetView_ = bar->addAction(tr("Reset view"), this, &SceneView::resetView);
  resetView_->setObjectName(QStringLiteral("actionResetView"));
  resetView_->setShortcut(QKeySequence(Qt::CTRL | Qt::Key_0));
  resetView_->setShortcutContext(Qt::WindowShortcut);
  depth_ = bar->addAction(tr("Colour by depth"));
  depth_->setObjectName(QStringLiteral("actionDepthColour"));
  depth_->setCheckable(true);
  depth_->setShortcut(QKeySequence(Qt::CTRL | Qt::Key_D));
  holes_ = bar->addAction(tr("Holes"));
  holes_->setCheckable(true);
  holes_->setChecked(true);
  mask_ = bar->addAction(tr("Mask"));
  mask_->setCheckable(true);
  mask_->setChecked(true);
  connect(depth_, &QAction::toggled, this, [this](bool on) {
    impl_->depth = on;
    rebuildScan();
  });
  connect(holes_, &QAction::toggled, this, [this](bool on) {
    impl_->holes->SetVisibility(on && impl_->holeCount > 0);
    impl_->widget->update();
  });
  connect(mask_, &QAction::toggled, this, [this] { rebuildPoints(); });

  auto* legend = new QLabel(
      tr("<span style='color:#fad228'>●</span> 22 hand landmarks  "
         "<span style='color:#28dc50'>●</span> 68 landmarks  "
         "<span style='color:#e628dc'>●</span> corrected  "
         "<span style='color:#3c78ff'>●</span> contour  "
         "<span style='color:#e61e1e'>●</span> hole  "
         "<span style='color:#28e6e6'>●</span> filled  · Ctrl+click: move the selected point here"),
      this);
  legend->setWordWrap(true);

  impl_->widget = new VtkWindow(*impl_, this);
  auto* layout = new QVBoxLayout(this);
  layout->setContentsMargins(0, 0, 0, 0);
  layout->setSpacing(0);
  layout->addWidget(bar);
  layout->addWidget(impl_->widget, 1);
  layout->addWidget(legend);

  connect(session_, &ReviewSession::scanChanged, this, [this] {
    rebuildScan();
    resetView();
  });
  connect(session_, &ReviewSession::pointsChanged, this, &SceneView::rebuildPoints);
  connect(session_, &ReviewSession::selectedPointChanged, this, &SceneView::rebuildSelection);
}

SceneView::~SceneView() {
  // The render window must let go of the X window before Qt destroys it.
  if (impl_->initialised) impl_->window->Finalize();
}

QWidget* SceneView::renderWidget() const { return impl_->widget; }
int SceneView::cloudPointCount() const { return impl_->cloudPoints; }
int SceneView::holeCount() const { return impl_->holeCount; }

void SceneView::rebuildScan() {
  const persona::ScanView* s = session_->scan();
  impl_->cloudPoints = 0;
  impl_->holeCount = 0;
  if (!s) {
    for (auto* a : {impl_->cloud.Get(), impl_->holes.Get()}) a->VisibilityOff();
    rebuildPoints();
    return;
  }
  // Surface: one vertex per valid cell, coloured from the photo or by depth.
  vtkNew<vtkPolyData> data;
  vtkNew<vtkPoints> points;
  points->SetDataTypeToDouble();
  points->SetNumberOfPoints(static_cast<vtkIdType>(s->valid.size()));
  vtkNew<vtkUnsignedCharArray> rgb;
  rgb->SetNumberOfComponents(3);
  rgb->SetNumberOfTuples(static_cast<vtkIdType>(s->valid.size()));
  vtkNew<vtkCellArray> verts;
  verts->AllocateExact(static_cast<vtkIdType>(s->valid.size()),
                       static_cast<vtkIdType>(s->valid.size()));
  const double span = s->zHigh - s->zLow;
  for (std::size_t k = 0; k < s->valid.size(); ++k) {
    const std::size_t c = s->valid[k];
    const auto id = static_cast<vtkIdType>(k);
    points->SetPoint(id, s->grid.x[c], s->grid.y[c], s->grid.z[c]);
    if (impl_->depth) {
      rgb->SetTypedTuple(id, ramp((s->grid.z[c] - s->zLow) / span).data());
    } else {
      rgb->SetTypedTuple(id, s->colors.data() + 3 * k);
    }
    verts->InsertNextCell(1, &id);
  }
  data->SetPoints(points);
  data->SetVerts(verts);
  data->GetPointData()->SetScalars(rgb);
  setData(impl_->cloud, data);
  impl_->gridRows = s->grid.rows;
  updatePointSize(*impl_, impl_->widget->height());
  impl_->cloud->SetVisibility(!s->valid.empty());
  impl_->cloudPoints = static_cast<int>(s->valid.size());

  std::vector<Rgb> holeColours;
  for (bool inHull : s->holeInHull) holeColours.push_back(inHull ? kFilled : kHole);
  if (!s->holes.empty()) setData(impl_->holes, pointCloud(s->holePositions, holeColours));
  impl_->holeCount = static_cast<int>(s->holes.size());
  impl_->holes->SetVisibility(holes_->isChecked() && !s->holes.empty());

  persona::Points3 hand;
  for (const auto& p : s->hand3)
    if (p) hand.push_back(*p);
  if (!hand.empty()) setData(impl_->hand, pointCloud(hand, {kHand}));
  impl_->hand->SetVisibility(!hand.empty());
  rebuildPoints();
}

void SceneView::rebuildPoints() {
  const persona::ScanView* s = session_->scan();
  if (!s) {
    for (auto* a :
         {impl_->hand.Get(), impl_->landmarks.Get(), impl_->contour.Get(), impl_->mask.Get()})
      a->VisibilityOff();
    rebuildSelection();
    return;
  }
  std::vector<Rgb> colours;
  for (std::size_t i = 0; i < s->landmarks.size(); ++i)
    colours.push_back(s->landmarkCorrected[i] ? kCorrected : kLandmark);
  const persona::Points3& lm = s->landmarks;
  if (!lm.empty()) setData(impl_->landmarks, pointCloud(lm, colours));
  impl_->landmarks->SetVisibility(!lm.empty());

  colours.clear();
  for (std::size_t i = 0; i < s->contour.size(); ++i)
    colours.push_back(s->contourCorrected[i] ? kCorrected : kContour);
  const persona::Points3& ct = s->contour;
  if (!ct.empty()) setData(impl_->contour, pointCloud(ct, colours));
  impl_->contour->SetVisibility(!ct.empty());

  // The fitted control mask as a wireframe.
  const persona::Points3& mk = s->mask;
  bool showMask = false;
  if (mask_->isChecked() && !s->maskTriangles.empty()) {
    // The standard mask's own triangles.
    vtkNew<vtkPolyData> wire;
    vtkNew<vtkPoints> points;
    for (const auto& p : mk) {  // vertices without depth are left out of the triangles
      const persona::Point3 q = p.allFinite() ? p : persona::Point3::Zero();
      points->InsertNextPoint(q.data());
    }
    vtkNew<vtkCellArray> polys;
    for (const auto& t : s->maskTriangles) {
      if (!mk[t[0]].allFinite() || !mk[t[1]].allFinite() || !mk[t[2]].allFinite()) continue;
      const vtkIdType ids[3] = {t[0], t[1], t[2]};
      polys->InsertNextCell(3, ids);
    }
    wire->SetPoints(points);
    wire->SetPolys(polys);
    setData(impl_->mask, wire);
    showMask = polys->GetNumberOfCells() > 0;
  } else if (mask_->isChecked() && mk.size() >= 3) {
    // A mask of another topology: its vertices triangulated in x, y.
    vtkNew<vtkDelaunay2D> tri;
    tri->SetInputData(pointCloud(mk, {kSelected}));
    tri->Update();
    vtkNew<vtkPolyData> wire;
    wire->DeepCopy(tri->GetOutput());
    setData(impl_->mask, wire);
    showMask = wire->GetNumberOfPolys() > 0;
  }
  impl_->mask->SetVisibility(showMask);
  rebuildSelection();
}

void SceneView::rebuildSelection() {
  const auto p = session_->pointPosition(session_->selectedPoint());
  if (p) setData(impl_->selected, pointCloud(persona::Points3{*p}, {kSelected}));
  impl_->selected->SetVisibility(p.has_value());
  impl_->widget->update();
}

void SceneView::resetView() {
  vtkCamera* cam = impl_->renderer->GetActiveCamera();
  double b[6];
  impl_->renderer->ComputeVisiblePropBounds(b);
  if (b[0] > b[1]) {
    impl_->widget->update();
    return;
  }
  const double c[3] = {(b[0] + b[1]) / 2, (b[2] + b[3]) / 2, (b[4] + b[5]) / 2};
  cam->SetFocalPoint(c);
  cam->SetPosition(c[0], c[1], c[2] + 1.0);  // frontal: the scanner's viewpoint
  cam->SetViewUp(0, 1, 0);
  impl_->renderer->ResetCamera();
  impl_->renderer->ResetCameraClippingRange();
  impl_->widget->update();
}

bool SceneView::pickAt(QPoint pos) {
  const persona::ScanView* s = session_->scan();
  if (!s || !impl_->initialised) return false;
  const qreal r = impl_->widget->devicePixelRatioF();
  const int x = static_cast<int>(pos.x() * r);
  const int y = static_cast<int>((impl_->widget->height() - 1 - pos.y()) * r);
  impl_->window->Render();
  if (!impl_->picker->Pick(x, y, 0, impl_->renderer) || impl_->picker->GetPointId() < 0) {
    emit session_->message(ReviewSession::Warning, tr("no surface point under the cursor"));
    return false;
  }
  const auto k = static_cast<std::size_t>(impl_->picker->GetPointId());
  if (k >= s->valid.size()) return false;
  if (!session_->selectedPoint().valid()) {
    emit session_->message(ReviewSession::Warning,
                           tr("select a landmark or contour point first (click it in the photo)"));
    return false;
  }
  return session_->movePointToCell(session_->selectedPoint(), s->valid[k]);
}

QImage SceneView::renderImage() {
  impl_->widget->ensureWindow();
  if (!impl_->initialised) return {};
  impl_->window->Render();
  vtkNew<vtkWindowToImageFilter> grab;
  grab->SetInput(impl_->window);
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
