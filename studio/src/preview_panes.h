#pragma once
// The Preview mode's panes: a video frame with text lines over it (the user's frame with the
// track's landmarks and per-component classes; the actor's chosen source frame), the avatar
// in VTK (rotatable; a native child window as SceneView does it, no VTK Qt module), and the
// timeline (per component the class of each keyframe as a coloured band, gaps dark, frames
// without the face black, keyframes ticked, the cursor; click or drag to scrub).
#include <QColor>
#include <QImage>
#include <QStringList>
#include <QWidget>
#include <memory>

#include "persona/avatar/avatar.h"
#include "video_frames.h"

namespace studio {

class PreviewSession;

class FramePane : public QWidget {
  Q_OBJECT
 public:
  explicit FramePane(const QString& name, QWidget* parent = nullptr);
  // The picture (kept alive by the frame), a title and coloured lines drawn over it.
  void show(QImage image, const QString& title, const QStringList& lines,
            const QList<QColor>& colours);
  QImage image() const { return image_; }
  QString title() const { return title_; }
  QStringList lines() const { return lines_; }
  QSize sizeHint() const override { return {320, 400}; }

 protected:
  void paintEvent(QPaintEvent*) override;

 private:
  QImage image_;
  QString title_;
  QStringList lines_;
  QList<QColor> colours_;
};

class AvatarView : public QWidget {
  Q_OBJECT
 public:
  explicit AvatarView(QWidget* parent = nullptr);
  ~AvatarView() override;
  // A new avatar (its rest vertices, triangles and colours); resets the camera.
  void setAvatar(const persona::avatar::Avatar& avatar);
  void setVertices(const persona::avatar::Vertices& vertices);
  void resetView();
  QWidget* renderWidget() const;
  // Renders now and returns the frame (blank image when nothing can be rendered).
  QImage renderImage();
  // Turns the camera about the face (degrees), as dragging does.
  void rotate(double azimuth, double elevation);
  QSize sizeHint() const override { return {400, 400}; }

  struct Impl;

 private:
  std::unique_ptr<Impl> impl_;
};

class Timeline : public QWidget {
  Q_OBJECT
 public:
  explicit Timeline(PreviewSession* session, QWidget* parent = nullptr);
  QSize sizeHint() const override;
  QSize minimumSizeHint() const override;
  // The position under x (widget pixels).
  int positionAt(int x) const;
  int xOf(int position) const;

 protected:
  void paintEvent(QPaintEvent*) override;
  void mousePressEvent(QMouseEvent* e) override;
  void mouseMoveEvent(QMouseEvent* e) override;

 private:
  PreviewSession* session_;
  static constexpr int kLeft = 70, kRow = 14, kTicks = 8;
};

QColor classColour(const std::string& label);

}  // namespace studio
