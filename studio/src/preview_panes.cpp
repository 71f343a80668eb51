#include "preview_panes.h"

#include <vtkActor.h>
#include <vtkCamera.h>
#include <vtkCellArray.h>
#include <vtkCommand.h>
#include <vtkGenericRenderWindowInteractor.h>
#include <vtkInteractorStyleTrackballCamera.h>
#include <vtkNew.h>
#include <vtkPointData.h>
#include <vtkPoints.h>
#include <vtkPolyData.h>
#include <vtkPolyDataMapper.h>
#include <vtkPolyDataNormals.h>
#include <vtkProperty.h>
#include <vtkRenderWindow.h>
#include <vtkRenderer.h>
#include <vtkSmartPointer.h>
#include <vtkUnsignedCharArray.h>

#include <QMouseEvent>
#include <QPainter>
#include <QVBoxLayout>
#include <algorithm>

#include "persona/avatar/preview.h"
#include "preview_session.h"
#include "vtk_native.h"

namespace studio {

QColor classColour(const std::string& label) {
  const auto c = persona::avatar::previewClassColour(label);
  return QColor(c[0], c[1], c[2]);
}

// ------------------------------------------------------------------ FramePane
FramePane::FramePane(const QString& name, QWidget* parent) : QWidget(parent) {
  setObjectName(name);
  setMinimumSize(160, 160);
  setSizePolicy(QSizePolicy::Expanding, QSizePolicy::Expanding);
}

void FramePane::show(QImage image, const QString& title, const QStringList& lines,
                     const QList<QColor>& colours) {
  image_ = std::move(image);
  title_ = title;
  lines_ = lines;
  colours_ = colours;
  update();
}

void FramePane::paintEvent(QPaintEvent*) {
  QPainter p(this);
  p.fillRect(rect(), QColor(24, 24, 28));
  if (!image_.isNull()) {
    const QSize s = image_.size().scaled(size(), Qt::KeepAspectRatio);
    const QRect r(QPoint((width() - s.width()) / 2, (height() - s.height()) / 2), s);
    p.setRenderHint(QPainter::SmoothPixmapTransform);
    p.drawImage(r, image_);
  }
  // Text with a dark outline, readable on any picture.
  QFont f = font();
  f.setBold(true);
  p.setFont(f);
  const int lh = p.fontMetrics().height();
  auto text = [&](const QString& s, int y, const QColor& c) {
    p.setPen(Qt::black);
    for (int dx = -1; dx <= 1; ++dx)
      for (int dy = -1; dy <= 1; ++dy)
        if (dx || dy) p.drawText(6 + dx, y + dy, s);
    p.setPen(c);
    p.drawText(6, y, s);
  };
  int y = lh + 2;
  text(title_, y, Qt::white);
  for (int i = 0; i < lines_.size(); ++i)
    text(lines_[i], y += lh, i < colours_.size() ? colours_[i] : QColor(200, 200, 200));
}

// ------------------------------------------------------------------ AvatarView
namespace {
// The native window VTK renders into (the recipe of docs/platform.md, as SceneView).
class AvatarWindow : public VtkNativeWindow {
 public:
  AvatarWindow(AvatarView::Impl& impl, QWidget* parent);
};
}  // namespace

struct AvatarView::Impl {
  vtkNew<vtkRenderer> renderer;
  vtkSmartPointer<vtkRenderWindow> window = vtkSmartPointer<vtkRenderWindow>::New();
  vtkNew<vtkGenericRenderWindowInteractor> interactor;
  vtkNew<vtkInteractorStyleTrackballCamera> style;
  vtkNew<vtkPolyData> mesh;
  vtkNew<vtkPoints> points;
  vtkNew<vtkPolyDataNormals> normals;
  vtkNew<vtkActor> actor;
  AvatarWindow* widget = nullptr;
  bool hasMesh = false;
  // The mesh at rest, which the view is framed on: a frame's expression (a dropped jaw) must
  // not move the camera that "Reset view" returns to.
  double restBounds[6] = {-1, 1, -1, 1, -1, 1};
};

namespace {
AvatarWindow::AvatarWindow(AvatarView::Impl& impl, QWidget* parent)
    : VtkNativeWindow(parent, impl.window, impl.interactor, impl.style) {
  setObjectName(QStringLiteral("avatarWindow"));
  setFocusPolicy(Qt::ClickFocus);
}
}  // namespace

AvatarView::AvatarView(QWidget* parent) : QWidget(parent), impl_(std::make_unique<Impl>()) {
  setObjectName(QStringLiteral("avatarView"));
  impl_->window->AddRenderer(impl_->renderer);
  impl_->window->SetMultiSamples(0);
  impl_->renderer->SetBackground(0.094, 0.094, 0.11);
  impl_->mesh->SetPoints(impl_->points);
  impl_->normals->SetInputData(impl_->mesh);
  impl_->normals->SplittingOff();
  impl_->normals->ConsistencyOff();
  vtkNew<vtkPolyDataMapper> mapper;
  mapper->SetInputConnection(impl_->normals->GetOutputPort());
  impl_->actor->SetMapper(mapper);
  impl_->actor->GetProperty()->SetInterpolationToGouraud();
  impl_->actor->VisibilityOff();
  impl_->renderer->AddActor(impl_->actor);
  impl_->widget = new AvatarWindow(*impl_, this);
  auto* layout = new QVBoxLayout(this);
  layout->setContentsMargins(0, 0, 0, 0);
  layout->addWidget(impl_->widget);
}

AvatarView::~AvatarView() = default;

QWidget* AvatarView::renderWidget() const { return impl_->widget; }

void AvatarView::setAvatar(const persona::avatar::Avatar& a) {
  vtkNew<vtkCellArray> cells;
  for (Eigen::Index t = 0; t < a.triangles.rows(); ++t) {
    const vtkIdType ids[3] = {a.triangles(t, 0), a.triangles(t, 1), a.triangles(t, 2)};
    cells->InsertNextCell(3, ids);
  }
  impl_->mesh->SetPolys(cells);
  vtkNew<vtkUnsignedCharArray> rgb;
  rgb->SetNumberOfComponents(3);
  rgb->SetName("rgb");
  rgb->SetNumberOfTuples(a.vertexCount());
  for (int v = 0; v < a.vertexCount(); ++v) {
    unsigned char c[3] = {200, 170, 150};
    if (a.colours.rows() == a.vertexCount())
      for (int k = 0; k < 3; ++k)
        c[k] = static_cast<unsigned char>(std::clamp(a.colours(v, k), 0.0f, 1.0f) * 255.0f + 0.5f);
    rgb->SetTypedTuple(v, c);
  }
  impl_->mesh->GetPointData()->SetScalars(rgb);
  impl_->hasMesh = true;
  impl_->actor->VisibilityOn();
  setVertices(a.vertices);
  double b[6];
  impl_->mesh->GetBounds(b);
  if (b[0] <= b[1]) std::copy(b, b + 6, impl_->restBounds);  // an empty mesh keeps the default
  resetView();
}

void AvatarView::setVertices(const persona::avatar::Vertices& v) {
  if (!impl_->hasMesh) return;
  impl_->points->SetNumberOfPoints(v.rows());
  for (Eigen::Index i = 0; i < v.rows(); ++i) impl_->points->SetPoint(i, v(i, 0), v(i, 1), v(i, 2));
  impl_->points->Modified();
  impl_->mesh->Modified();
  impl_->widget->update();
}

void AvatarView::resetView() {
  // From the front of the face (z towards the viewer, y up), as the engine's renderer.
  vtkCamera* cam = impl_->renderer->GetActiveCamera();
  cam->SetFocalPoint(0, 0, 0);
  cam->SetPosition(0, 0, 1);
  cam->SetViewUp(0, 1, 0);
  impl_->renderer->ResetCamera(impl_->restBounds);
  cam->Zoom(1.35);
  impl_->renderer->ResetCameraClippingRange();  // on what is shown, expression and all
  impl_->widget->update();
}

void AvatarView::rotate(double azimuth, double elevation) {
  vtkCamera* cam = impl_->renderer->GetActiveCamera();
  cam->Azimuth(azimuth);
  cam->Elevation(elevation);
  cam->OrthogonalizeViewUp();
  impl_->renderer->ResetCameraClippingRange();
  impl_->widget->update();
}

QImage AvatarView::renderImage() {
  impl_->widget->ensureWindow();
  if (!impl_->widget->attached()) return {};
  return grabVtkWindow(impl_->window);
}

// ------------------------------------------------------------------ Timeline
Timeline::Timeline(PreviewSession* session, QWidget* parent) : QWidget(parent), session_(session) {
  setObjectName(QStringLiteral("previewTimeline"));
  setSizePolicy(QSizePolicy::Expanding, QSizePolicy::Fixed);
  setToolTip(
      tr("Per component the class of each keyframe; dark grey: no keyframe, black: face "
         "not tracked; ticks: keyframes. Click or drag to scrub."));
  connect(session_, &PreviewSession::loaded, this, [this] {
    updateGeometry();
    update();
  });
  connect(session_, &PreviewSession::positionChanged, this, qOverload<>(&QWidget::update));
}

QSize Timeline::sizeHint() const {
  const int rows =
      session_->isLoaded() ? static_cast<int>(session_->inputs()->keyframes.components.size()) : 3;
  return {600, kTicks + 4 + kRow * std::max(rows, 1) + 6};
}
QSize Timeline::minimumSizeHint() const { return {200, sizeHint().height()}; }

int Timeline::xOf(int position) const {
  const int n = std::max(1, session_->frameCount());
  const int w = std::max(1, width() - kLeft - 6);
  return kLeft + static_cast<int>((position + 0.5) * w / n);
}

int Timeline::positionAt(int x) const {
  const int n = std::max(1, session_->frameCount());
  const int w = std::max(1, width() - kLeft - 6);
  return std::clamp(static_cast<int>(std::floor(double(x - kLeft) * n / w)), 0, n - 1);
}

void Timeline::paintEvent(QPaintEvent*) {
  QPainter p(this);
  p.fillRect(rect(), QColor(24, 24, 28));
  if (!session_->isLoaded()) return;
  const auto& kf = session_->inputs()->keyframes;
  const int n = static_cast<int>(kf.frames.size()), w = std::max(1, width() - kLeft - 6);
  auto x0 = [&](int j) { return kLeft + static_cast<int>(static_cast<long long>(j) * w / n); };
  // Keyframes as ticks on the top row.
  p.setPen(QColor(230, 230, 230));
  for (int j = 0; j < n; ++j)
    if (kf.frames[static_cast<std::size_t>(j)].keyframe())
      p.drawLine((x0(j) + x0(j + 1)) / 2, 1, (x0(j) + x0(j + 1)) / 2, kTicks);
  p.setPen(QColor(200, 200, 200));
  QFont f = font();
  f.setPointSizeF(std::max(6.0, f.pointSizeF() * 0.8));
  p.setFont(f);
  const int top = kTicks + 4;
  for (std::size_t k = 0; k < kf.components.size(); ++k) {
    const int y = top + kRow * static_cast<int>(k);
    p.setPen(QColor(200, 200, 200));
    p.drawText(QRect(4, y, kLeft - 8, kRow), Qt::AlignVCenter | Qt::AlignLeft,
               QString::fromStdString(kf.components[k]));
    for (int j = 0; j < n; ++j) {
      const auto& g = kf.frames[static_cast<std::size_t>(j)];
      QColor c(0, 0, 0);
      if (g.tracked)
        c = g.components[k].matched() ? classColour(g.components[k].matchedClass)
                                      : QColor(60, 60, 66);
      p.fillRect(QRect(x0(j), y + 2, std::max(1, x0(j + 1) - x0(j)), kRow - 3), c);
    }
  }
  const int cx = xOf(session_->position());
  p.setPen(QPen(Qt::white, 2));
  p.drawLine(cx, 0, cx, top + kRow * static_cast<int>(kf.components.size()));
}

void Timeline::mousePressEvent(QMouseEvent* e) {
  session_->setPlaying(false);
  session_->setPosition(positionAt(static_cast<int>(e->position().x())));
}

void Timeline::mouseMoveEvent(QMouseEvent* e) {
  if (e->buttons() & Qt::LeftButton)
    session_->setPosition(positionAt(static_cast<int>(e->position().x())));
}

}  // namespace studio
