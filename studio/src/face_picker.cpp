#include "face_picker.h"

#include <QMouseEvent>
#include <QPainter>

namespace studio {

FacePicker::FacePicker(QWidget* parent) : QWidget(parent) {
  setObjectName(QStringLiteral("facePicker"));
  setMinimumSize(320, 200);
  setCursor(Qt::PointingHandCursor);
  setToolTip(tr("Click the face to follow"));
}

void FacePicker::setFrame(const persona::FrameFaces& frame) {
  image_ = QImage(frame.image.rgb.data(), frame.image.width, frame.image.height,
                  frame.image.width * 3, QImage::Format_RGB888)
               .copy();
  faces_ = frame.faces;
  frame_ = frame.frame;
  choice_.reset();
  update();
}

QRectF FacePicker::target() const {
  if (image_.isNull()) return {};
  const QSizeF s = QSizeF(image_.size()).scaled(QSizeF(size()), Qt::KeepAspectRatio);
  return {QPointF((width() - s.width()) / 2, (height() - s.height()) / 2), s};
}

QPointF FacePicker::toWidget(double x, double y) const {
  const QRectF t = target();
  if (t.isEmpty()) return {};
  return {t.left() + x * t.width() / image_.width(), t.top() + y * t.height() / image_.height()};
}

bool FacePicker::pickAt(double x, double y) {
  persona::TrackOptions o;
  if (!persona::followFaceAt(faces_, x, y, o, frame_)) return false;
  choice_ = o;
  int index = 0;
  for (std::size_t i = 0; i < faces_.size(); ++i)
    if (faces_[i].box.x == o.box.x && faces_[i].box.y == o.box.y &&
        faces_[i].box.width == o.box.width && faces_[i].box.height == o.box.height)
      index = static_cast<int>(i);
  update();
  emit picked(index);
  return true;
}

void FacePicker::paintEvent(QPaintEvent*) {
  QPainter p(this);
  p.fillRect(rect(), QColor(33, 35, 43));
  if (image_.isNull()) {
    p.setPen(Qt::lightGray);
    p.drawText(rect(), Qt::AlignCenter, tr("Detect faces to choose whom to follow"));
    return;
  }
  p.setRenderHint(QPainter::SmoothPixmapTransform);
  p.drawImage(target(), image_);
  for (std::size_t i = 0; i < faces_.size(); ++i) {
    const auto& b = faces_[i].box;
    const bool chosen = choice_ && choice_->box.x == b.x && choice_->box.y == b.y &&
                        choice_->box.width == b.width && choice_->box.height == b.height;
    p.setPen(QPen(chosen ? QColor(46, 204, 113) : QColor(241, 196, 15), chosen ? 3 : 2));
    const QRectF r(toWidget(b.x, b.y), toWidget(b.x + b.width, b.y + b.height));
    p.drawRect(r);
    p.drawText(r.topLeft() + QPointF(3, -4),
               tr("face %1 (%2)").arg(i + 1).arg(faces_[i].score, 0, 'f', 2));
  }
}

void FacePicker::mousePressEvent(QMouseEvent* e) {
  const QRectF t = target();
  if (t.isEmpty() || !t.contains(e->position())) return;
  pickAt((e->position().x() - t.left()) * image_.width() / t.width(),
         (e->position().y() - t.top()) * image_.height() / t.height());
}

}  // namespace studio
