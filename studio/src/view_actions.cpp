#include "view_actions.h"

#include <QAction>
#include <QWidget>
#include <algorithm>

#include "photo_view.h"
#include "review_session.h"
#include "scene_view.h"

namespace studio {

ViewActions::ViewActions(ReviewSession* session, PhotoView* photo, SceneView* scene,
                         QWidget* window)
    : QObject(window), session_(session), window_(window) {
  connect(add(tr("Next point"), QStringLiteral("actionNextPoint"), {QKeySequence(Qt::Key_J)},
              tr("Select the next landmark (then the contour points)")),
          &QAction::triggered, this, [this] { selectNext(+1); });
  connect(add(tr("Previous point"), QStringLiteral("actionPreviousPoint"),
              {QKeySequence(Qt::Key_K)}, tr("Select the previous landmark")),
          &QAction::triggered, this, [this] { selectNext(-1); });
  connect(
      add(tr("Deselect point"), QStringLiteral("actionDeselect"),
          {QKeySequence(Qt::Key_Escape), QKeySequence(Qt::Key_Q)}, tr("Clear the point selection")),
      &QAction::triggered, this, [this] { session_->selectPoint({}); });
  connect(add(tr("Zoom on the selection"), QStringLiteral("actionZoomSelection"),
              {QKeySequence(Qt::Key_Z)}, tr("Centre both views on the selected point")),
          &QAction::triggered, this, [photo, scene] {
            photo->zoomToSelection();
            scene->zoomToSelection();
          });
  connect(add(tr("Reset both views"), QStringLiteral("actionResetViews"),
              {QKeySequence(Qt::CTRL | Qt::Key_0)}, tr("Fit the photo and reset the 3D view")),
          &QAction::triggered, this, [photo, scene] {
            photo->fitPhoto();
            scene->resetView();
          });
  connect(add(tr("Fit the photo"), QStringLiteral("actionFitPhoto"), {QKeySequence(Qt::Key_F)},
              tr("Show the whole photo")),
          &QAction::triggered, photo, &PhotoView::fitPhoto);
  connect(add(tr("Photo at 100 %"), QStringLiteral("actionActualSize"), {QKeySequence(Qt::Key_1)},
              tr("One photo pixel per screen pixel")),
          &QAction::triggered, photo, &PhotoView::actualSize);
  QAction* compare = add(tr("Compare the 22 database landmarks with the 68"),
                         QStringLiteral("actionCompareLandmarks"), {QKeySequence(Qt::Key_C)},
                         tr("Join each database landmark to its iBUG counterpart in the photo"));
  compare->setCheckable(true);
  connect(compare, &QAction::toggled, photo, &PhotoView::setShowCounterparts);
}

QAction* ViewActions::add(const QString& text, const QString& name, const QList<QKeySequence>& keys,
                          const QString& tip) {
  auto* a = new QAction(text, window_);
  a->setObjectName(name);
  a->setShortcuts(keys);
  a->setShortcutContext(Qt::WindowShortcut);
  a->setToolTip(tip);
  window_->addAction(a);
  actions_.append(a);
  return a;
}

void ViewActions::selectNext(int delta) {
  const persona::ScanView* s = session_->scan();
  if (!s) return;
  std::vector<PointRef> order;
  for (std::size_t i = 0; i < s->landmarks.size(); ++i)
    if (s->landmarks[i].allFinite()) order.push_back({PointKind::Landmark, static_cast<int>(i)});
  for (std::size_t i = 0; i < s->contour.size(); ++i)
    if (s->contour[i].allFinite()) order.push_back({PointKind::Contour, static_cast<int>(i)});
  if (order.empty()) return;
  const auto it = std::find(order.begin(), order.end(), session_->selectedPoint());
  const int n = static_cast<int>(order.size());
  const int at = it == order.end() ? (delta > 0 ? -1 : 0) : static_cast<int>(it - order.begin());
  session_->selectPoint(order[static_cast<std::size_t>(((at + delta) % n + n) % n)]);
}

}  // namespace studio
