#include "scene_view.h"

#include <vtkActor.h>
#include <vtkCallbackCommand.h>
#include <vtkCamera.h>
#include <vtkCellArray.h>
#include <vtkCommand.h>
#include <vtkDelaunay2D.h>
#include <vtkGenericRenderWindowInteractor.h>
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

#include <QAction>
#include <QHBoxLayout>
#include <QLabel>
#include <QMenu>
#include <QMouseEvent>
#include <QSpinBox>
#include <QToolBar>
#include <QToolButton>
#include <QToolTip>
#include <QVBoxLayout>
#include <QWheelEvent>
#include <algorithm>
#include <array>
#include <cmath>

#include "depth_bar.h"
#include "depth_ramp.h"
#include "review_session.h"
#include "vtk_native.h"

namespace studio {

namespace {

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
class VtkWindow : public VtkNativeWindow {
 public:
  VtkWindow(SceneView::Impl& impl, SceneView* owner);

 protected:
  void beforeAttach() override;
  void resized(int w, int h) override;
  void mousePressEvent(QMouseEvent* e) override;
  void mouseReleaseEvent(QMouseEvent* e) override;
  void mouseMoveEvent(QMouseEvent* e) override;

 private:
  SceneView::Impl& impl_;
  SceneView* owner_;
  QPoint pressAt_;
  bool leftDown_ = false;
};

// Three unit lines from the origin: x red, y green, z blue.
vtkSmartPointer<vtkPolyData> axesLines() {
  auto data = vtkSmartPointer<vtkPolyData>::New();
  vtkNew<vtkPoints> points;
  vtkNew<vtkCellArray> lines;
  vtkNew<vtkUnsignedCharArray> rgb;
  rgb->SetNumberOfComponents(3);
  const Rgb colours[3] = {{235, 60, 60}, {60, 220, 60}, {70, 120, 255}};
  for (int k = 0; k < 3; ++k) {
    double end[3] = {0, 0, 0};
    end[k] = 1.0;
    const vtkIdType a = points->InsertNextPoint(0, 0, 0), b = points->InsertNextPoint(end);
    const vtkIdType ids[2] = {a, b};
    lines->InsertNextCell(2, ids);
    rgb->InsertNextTypedTuple(colours[k].data());
    rgb->InsertNextTypedTuple(colours[k].data());
  }
  data->SetPoints(points);
  data->SetLines(lines);
  data->GetPointData()->SetScalars(rgb);
  return data;
}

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
                            mask = makeActor(1, false), axes = makeActor(1, false);
  vtkNew<vtkRenderer> axesRenderer;  // the corner with the orientation axes
  vtkNew<vtkCallbackCommand> syncAxes;
  VtkWindow* widget = nullptr;
  int pointSize = 0;  // 0: automatic
  bool depth = false;
  int cloudPoints = 0;
  int holeCount = 0;
  int gridRows = 0;
};

namespace {
// Points about as large as a grid cell appears in the reset view, so the surface reads as a
// surface at every grid density and window size.
void updatePointSize(SceneView::Impl& impl, int height) {
  const double size =
      impl.pointSize > 0
          ? impl.pointSize
          : std::clamp(std::round(0.9 * std::max(1, height) / std::max(1, impl.gridRows)), 2.0,
                       6.0);
  impl.cloud->GetProperty()->SetPointSize(static_cast<float>(size));
}

// Before each render: the axes' camera looks along the main camera's direction.
void syncAxesCamera(vtkObject*, unsigned long, void* client, void*) {
  auto& impl = *static_cast<SceneView::Impl*>(client);
  vtkCamera* main = impl.renderer->GetActiveCamera();
  vtkCamera* cam = impl.axesRenderer->GetActiveCamera();
  double d[3];
  main->GetDirectionOfProjection(d);
  cam->SetFocalPoint(0.35, 0.35, 0.35);
  cam->SetPosition(0.35 - 4 * d[0], 0.35 - 4 * d[1], 0.35 - 4 * d[2]);
  cam->SetViewUp(main->GetViewUp());
  impl.axesRenderer->ResetCameraClippingRange();
}
}  // namespace

namespace {

VtkWindow::VtkWindow(SceneView::Impl& impl, SceneView* owner)
    : VtkNativeWindow(owner, impl.window, impl.interactor, impl.style), impl_(impl), owner_(owner) {
  setObjectName(QStringLiteral("vtkWindow"));
  setFocusPolicy(Qt::StrongFocus);
  setMouseTracking(true);  // hover labels
  setMinimumSize(200, 200);
}

void VtkWindow::beforeAttach() { impl_.interactor->SetPicker(impl_.picker); }

void VtkWindow::resized(int w, int h) {
  // The axes' corner is square: 16 % of the shorter side.
  const double side = 0.16 * std::max(1, std::min(w, h));
  impl_.axesRenderer->SetViewport(0.0, 0.0, side / std::max(1, w), side / std::max(1, h));
  updatePointSize(impl_, h);
}

void VtkWindow::mousePressEvent(QMouseEvent* e) {
  setFocus();
  if (e->button() == Qt::LeftButton && (e->modifiers() & Qt::ControlModifier)) {
    owner_->pickAt(e->position().toPoint());
    return;
  }
  if (e->button() == Qt::LeftButton) {
    pressAt_ = e->position().toPoint();
    leftDown_ = true;
  }
  VtkNativeWindow::mousePressEvent(e);
}

void VtkWindow::mouseReleaseEvent(QMouseEvent* e) {
  VtkNativeWindow::mouseReleaseEvent(e);
  // A click without a drag selects the point under the pointer.
  if (e->button() == Qt::LeftButton) {
    if (leftDown_ && (e->position().toPoint() - pressAt_).manhattanLength() <= 3)
      owner_->selectAt(e->position().toPoint());
    leftDown_ = false;
  }
}

void VtkWindow::mouseMoveEvent(QMouseEvent* e) {
  VtkNativeWindow::mouseMoveEvent(e);
  if (e->buttons() == Qt::NoButton) {
    const QString label = owner_->hoverAt(e->position().toPoint());
    if (label.isEmpty())
      QToolTip::hideText();
    else
      QToolTip::showText(e->globalPosition().toPoint(), label, this);
  }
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
  // Orientation axes in the lower left corner, drawn over the scene.
  impl_->window->SetNumberOfLayers(2);
  impl_->axesRenderer->SetLayer(1);
  impl_->axesRenderer->SetViewport(0.0, 0.0, 0.16, 0.16);
  impl_->axesRenderer->InteractiveOff();
  impl_->axes->GetProperty()->SetLineWidth(2.5f);
  setData(impl_->axes, axesLines());
  impl_->axesRenderer->AddActor(impl_->axes);
  impl_->window->AddRenderer(impl_->axesRenderer);
  impl_->syncAxes->SetCallback(syncAxesCamera);
  impl_->syncAxes->SetClientData(impl_.get());
  impl_->renderer->AddObserver(vtkCommand::StartEvent, impl_->syncAxes);
  impl_->picker->SetTolerance(0.01);
  impl_->picker->PickFromListOn();
  impl_->picker->AddPickList(impl_->cloud);

  // A vertical toolbar beside the view: it never runs out of room (no overflow menu)
  // however narrow the pane is made.
  auto* bar = new QToolBar(this);
  bar->setObjectName(QStringLiteral("sceneToolBar"));
  bar->setOrientation(Qt::Vertical);
  bar->setToolButtonStyle(Qt::ToolButtonTextOnly);
  bar->setIconSize(QSize(16, 16));
  // Toggles read as on: a filled, coloured button.
  bar->setStyleSheet(QStringLiteral(
      "QToolButton { padding: 2px 5px; }"
      "QToolButton:checked { background: #2f6fc0; color: white; border: 1px solid #1d4f8f;"
      " border-radius: 3px; }"));
  resetView_ = bar->addAction(tr("Reset"), this, &SceneView::resetView);
  resetView_->setObjectName(QStringLiteral("actionResetView"));
  resetView_->setText(tr("Reset 3D view"));
  resetView_->setIconText(tr("Reset"));
  resetView_->setToolTip(tr("Reset the 3D view to the scanner's viewpoint (R)"));
  resetView_->setShortcut(QKeySequence(Qt::Key_R));
  resetView_->setShortcutContext(Qt::WindowShortcut);
  depth_ = bar->addAction(tr("Depth"));
  depth_->setObjectName(QStringLiteral("actionDepthColour"));
  depth_->setText(tr("Colour by depth"));
  depth_->setIconText(tr("Depth"));
  depth_->setToolTip(tr("Colour the surface by depth instead of the photo (Ctrl+D)"));
  depth_->setCheckable(true);
  depth_->setShortcut(QKeySequence(Qt::CTRL | Qt::Key_D));
  holes_ = bar->addAction(tr("Holes"));
  holes_->setObjectName(QStringLiteral("actionHoles"));
  holes_->setToolTip(tr("Show the holes: red, or cyan where preprocessing fills them"));
  holes_->setCheckable(true);
  holes_->setChecked(true);
  mask_ = bar->addAction(tr("Mask"));
  mask_->setObjectName(QStringLiteral("actionMask"));
  mask_->setToolTip(tr("Show the fitted control mask as a wireframe"));
  mask_->setCheckable(true);
  mask_->setChecked(true);
  axes_ = bar->addAction(tr("Axes"));
  axes_->setObjectName(QStringLiteral("actionAxes"));
  axes_->setToolTip(
      tr("Orientation axes in the corner: x red, y green, z blue (towards the "
         "scanner)"));
  axes_->setCheckable(true);
  axes_->setChecked(true);
  auto* viewMenu = new QMenu(this);
  const std::pair<StandardView, std::pair<const char*, Qt::Key>> standard[] = {
      {StandardView::Front, {QT_TR_NOOP("Front"), Qt::Key_5}},
      {StandardView::Back, {QT_TR_NOOP("Back"), Qt::Key_0}},
      {StandardView::Top, {QT_TR_NOOP("Top"), Qt::Key_8}},
      {StandardView::Bottom, {QT_TR_NOOP("Bottom"), Qt::Key_2}},
      {StandardView::Left, {QT_TR_NOOP("Left"), Qt::Key_4}},
      {StandardView::Right, {QT_TR_NOOP("Right"), Qt::Key_6}}};
  for (const auto& [view, spec] : standard) {
    QAction* a = viewMenu->addAction(tr("%1 view").arg(tr(spec.first)));
    a->setObjectName(QStringLiteral("actionView%1").arg(QString::fromLatin1(spec.first)));
    a->setShortcuts({QKeySequence(spec.second), QKeySequence(Qt::KeypadModifier | spec.second)});
    a->setShortcutContext(Qt::WindowShortcut);
    connect(a, &QAction::triggered, this, [this, v = view] { setStandardView(v); });
    views_.append(a);
  }
  auto* viewButton = new QToolButton(bar);
  viewButton->setObjectName(QStringLiteral("standardViewsButton"));
  viewButton->setText(tr("View"));
  viewButton->setToolTip(tr("Standard views: 5 front, 0 back, 8 top, 2 bottom, 4 left, 6 right"));
  viewButton->setMenu(viewMenu);
  viewButton->setPopupMode(QToolButton::InstantPopup);
  bar->addWidget(viewButton);
  pointSize_ = new QSpinBox(bar);
  pointSize_->setObjectName(QStringLiteral("pointSize"));
  pointSize_->setRange(0, 12);
  pointSize_->setSpecialValueText(tr("auto"));
  pointSize_->setPrefix(tr("pt "));
  pointSize_->setMaximumWidth(64);
  pointSize_->setToolTip(tr("Size of the surface's points in pixels (auto: about one grid cell)"));
  bar->addWidget(pointSize_);
  connect(pointSize_, &QSpinBox::valueChanged, this, [this](int v) {
    impl_->pointSize = v;
    updatePointSize(*impl_, impl_->widget->height());
    impl_->widget->update();
  });
  connect(depth_, &QAction::toggled, this, [this](bool on) {
    impl_->depth = on;
    rebuildScan();
  });
  connect(holes_, &QAction::toggled, this, [this](bool on) {
    impl_->holes->SetVisibility(on && impl_->holeCount > 0);
    impl_->widget->update();
  });
  connect(mask_, &QAction::toggled, this, [this] { rebuildPoints(); });
  connect(axes_, &QAction::toggled, this, [this](bool on) {
    impl_->axes->SetVisibility(on);
    impl_->widget->update();
  });

  auto* legend = new QLabel(
      tr("<span style='color:#fad228'>●</span> 22 database landmarks  "
         "<span style='color:#28dc50'>●</span> 68 landmarks  "
         "<span style='color:#e628dc'>●</span> corrected  "
         "<span style='color:#3c78ff'>●</span> contour  "
         "<span style='color:#e61e1e'>●</span> hole  "
         "<span style='color:#28e6e6'>●</span> filled  · click: select · Ctrl+click: move the "
         "selected point here"),
      this);
  legend->setWordWrap(true);
  depthBar_ = new DepthBar(this);
  depthBar_->hide();

  impl_->widget = new VtkWindow(*impl_, this);
  auto* layout = new QVBoxLayout(this);
  layout->setContentsMargins(0, 0, 0, 0);
  layout->setSpacing(0);
  auto* row = new QHBoxLayout;
  row->setContentsMargins(0, 0, 0, 0);
  row->setSpacing(0);
  row->addWidget(bar);
  row->addWidget(impl_->widget, 1);
  row->addWidget(depthBar_);
  layout->addLayout(row, 1);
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
  if (impl_->widget->attached()) impl_->window->Finalize();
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
    depthBar_->hide();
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
      rgb->SetTypedTuple(id, depthRamp((s->grid.z[c] - s->zLow) / span).data());
    } else {
      rgb->SetTypedTuple(id, s->colors.data() + 3 * k);
    }
    verts->InsertNextCell(1, &id);
  }
  data->SetPoints(points);
  data->SetVerts(verts);
  data->GetPointData()->SetScalars(rgb);
  setData(impl_->cloud, data);
  depthBar_->setRange(s->zLow, s->zHigh);
  depthBar_->setVisible(impl_->depth);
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
  if (!s || !impl_->widget->attached()) return false;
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

std::optional<QPoint> SceneView::pointPosition(PointRef p) {
  const auto world = session_->pointPosition(p);
  if (!world || !impl_->widget->attached()) return std::nullopt;
  double offset[3];
  impl_->landmarks->GetPosition(offset);  // the overlays sit in front of the surface
  vtkRenderer* ren = impl_->renderer;
  ren->SetWorldPoint(world->x() + offset[0], world->y() + offset[1], world->z() + offset[2], 1.0);
  ren->WorldToDisplay();
  double d[3];
  ren->GetDisplayPoint(d);
  if (d[2] < 0.0 || d[2] > 1.0) return std::nullopt;  // outside the clipping range
  const qreal r = impl_->widget->devicePixelRatioF();
  return QPoint(static_cast<int>(std::lround(d[0] / r)),
                static_cast<int>(std::lround(impl_->widget->height() - 1 - d[1] / r)));
}

std::optional<PointRef> SceneView::pointAt(QPoint pos) {
  const persona::ScanView* s = session_->scan();
  if (!s) return std::nullopt;
  std::optional<PointRef> best;
  double bestD = 10.0;
  auto scan = [&](PointKind kind, std::size_t n) {
    for (std::size_t i = 0; i < n; ++i) {
      const PointRef p{kind, static_cast<int>(i)};
      const auto at = pointPosition(p);
      if (!at) continue;
      const double d = std::hypot(at->x() - pos.x(), at->y() - pos.y());
      if (d < bestD) {  // a tie goes to the landmark (scanned first)
        bestD = d;
        best = p;
      }
    }
  };
  scan(PointKind::Landmark, s->landmarks.size());
  scan(PointKind::Contour, s->contour.size());
  return best;
}

bool SceneView::selectAt(QPoint pos) {
  const auto p = pointAt(pos);
  if (!p) return false;
  session_->selectPoint(*p);
  return true;
}

QString SceneView::hoverAt(QPoint pos) {
  const auto p = pointAt(pos);
  hover_ = !p ? QString()
           : p->kind == PointKind::Landmark
               ? tr("landmark %1 · %2")
                     .arg(p->index)
                     .arg(QString::fromStdString(persona::ibug::pointName(p->index)))
               : tr("contour point %1").arg(p->index);
  return hover_;
}

std::array<double, 3> SceneView::viewDirection() const {
  vtkCamera* cam = impl_->renderer->GetActiveCamera();
  double f[3], p[3];
  cam->GetFocalPoint(f);
  cam->GetPosition(p);
  std::array<double, 3> d{p[0] - f[0], p[1] - f[1], p[2] - f[2]};
  const double n = std::sqrt(d[0] * d[0] + d[1] * d[1] + d[2] * d[2]);
  for (double& v : d) v /= n > 0 ? n : 1.0;
  return d;
}

double SceneView::cameraDistance() const {
  return impl_->renderer->GetActiveCamera()->GetDistance();
}

double SceneView::surfacePointSize() const { return impl_->cloud->GetProperty()->GetPointSize(); }

void SceneView::setStandardView(StandardView v) {
  resetView();  // frames the scan from the front
  vtkCamera* cam = impl_->renderer->GetActiveCamera();
  double f[3];
  cam->GetFocalPoint(f);
  const double dist = cam->GetDistance();
  double dir[3] = {0, 0, 1}, up[3] = {0, 1, 0};
  switch (v) {
    case StandardView::Front:
      break;
    case StandardView::Back:
      dir[2] = -1;
      break;
    case StandardView::Top:
      dir[1] = 1, dir[2] = 0, up[1] = 0, up[2] = -1;
      break;
    case StandardView::Bottom:
      dir[1] = -1, dir[2] = 0, up[1] = 0, up[2] = 1;
      break;
    case StandardView::Left:  // the viewer's left (the subject's right, -x)
      dir[0] = -1, dir[2] = 0;
      break;
    case StandardView::Right:
      dir[0] = 1, dir[2] = 0;
      break;
  }
  cam->SetPosition(f[0] + dist * dir[0], f[1] + dist * dir[1], f[2] + dist * dir[2]);
  cam->SetViewUp(up);
  impl_->renderer->ResetCameraClippingRange();
  impl_->widget->update();
}

void SceneView::zoomToSelection() {
  const auto p = session_->pointPosition(session_->selectedPoint());
  if (!p) return;
  vtkCamera* cam = impl_->renderer->GetActiveCamera();
  double f[3], pos[3];
  cam->GetFocalPoint(f);
  cam->GetPosition(pos);
  const double dist = cam->GetDistance();
  const double d[3] = {(pos[0] - f[0]) / dist, (pos[1] - f[1]) / dist, (pos[2] - f[2]) / dist};
  const double now = std::max(dist / 4, 20.0);
  cam->SetFocalPoint(p->data());
  cam->SetPosition(p->x() + now * d[0], p->y() + now * d[1], p->z() + now * d[2]);
  impl_->renderer->ResetCameraClippingRange();
  impl_->widget->update();
}

QImage SceneView::renderImage() {
  impl_->widget->ensureWindow();
  if (!impl_->widget->attached()) return {};
  return grabVtkWindow(impl_->window);
}

}  // namespace studio
