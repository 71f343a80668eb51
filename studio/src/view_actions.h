#pragma once
// The keyboard habits reviewers bring from landmarker.io and CloudCompare, as window-wide
// actions over the photo and the 3D view: j / k next / previous point, Esc or q deselect,
// Z zoom on the selection (both views), Ctrl+0 reset both views, F fit the photo, 1 the
// photo at 100 %, and "compare with the 68" (lines from the 22 database landmarks to their
// iBUG counterparts). Letter keys do not fire while a text field has the focus.
#include <QList>
#include <QObject>

class QAction;
class QWidget;

namespace studio {

class ReviewSession;
class PhotoView;
class SceneView;

class ViewActions : public QObject {
  Q_OBJECT
 public:
  // The actions are added to 'window' so their shortcuts work wherever the focus is.
  ViewActions(ReviewSession* session, PhotoView* photo, SceneView* scene, QWidget* window);
  QList<QAction*> actions() const { return actions_; }

 public slots:
  // The next / previous landmark, then the contour points, wrapping around.
  void selectNext(int delta);

 private:
  QAction* add(const QString& text, const QString& name, const QList<QKeySequence>& keys,
               const QString& tip);

  ReviewSession* session_;
  QWidget* window_;
  QList<QAction*> actions_;
};

}  // namespace studio
