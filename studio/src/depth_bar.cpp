#include "depth_bar.h"

#include <QPainter>

#include "depth_ramp.h"

namespace studio {

DepthBar::DepthBar(QWidget* parent) : QWidget(parent) {
  setObjectName(QStringLiteral("depthBar"));
  setToolTip(tr("Depth (z, mm): red is nearest the scanner, blue farthest"));
  setSizePolicy(QSizePolicy::Fixed, QSizePolicy::Expanding);
}

void DepthBar::setRange(double low, double high) {
  low_ = low;
  high_ = high;
  update();
}

QSize DepthBar::sizeHint() const {
  return {fontMetrics().horizontalAdvance(QStringLiteral("-000.0 mm")) + 24, 200};
}

void DepthBar::paintEvent(QPaintEvent*) {
  QPainter p(this);
  p.fillRect(rect(), QColor(33, 35, 43));
  const int th = fontMetrics().height();
  const QRect bar(4, th, 12, std::max(10, height() - 2 * th));
  for (int y = 0; y < bar.height(); ++y) {
    const Rgb c = depthRamp(1.0 - double(y) / std::max(1, bar.height() - 1));
    p.setPen(QColor(c[0], c[1], c[2]));
    p.drawLine(bar.left(), bar.top() + y, bar.right(), bar.top() + y);
  }
  p.setPen(Qt::white);
  const int x = bar.right() + 4;
  auto label = [&](double t, double value) {
    const int y = bar.top() + static_cast<int>((1.0 - t) * (bar.height() - 1));
    p.drawLine(bar.right() + 1, y, bar.right() + 3, y);
    p.drawText(QRect(x, y - th / 2, width() - x, th), Qt::AlignLeft | Qt::AlignVCenter,
               QStringLiteral("%1 mm").arg(value, 0, 'f', 1));
  };
  label(1.0, high_);
  label(0.5, 0.5 * (low_ + high_));
  label(0.0, low_);
}

}  // namespace studio
