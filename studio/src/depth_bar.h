#pragma once
// The colour scale of "colour by depth": the ramp from the nearest depth (top, red) to the
// farthest (bottom, blue), labelled in mm of the scan frame's z.
#include <QWidget>

namespace studio {

class DepthBar : public QWidget {
  Q_OBJECT
 public:
  explicit DepthBar(QWidget* parent = nullptr);
  void setRange(double low, double high);
  double low() const { return low_; }
  double high() const { return high_; }
  QSize sizeHint() const override;

 protected:
  void paintEvent(QPaintEvent*) override;

 private:
  double low_ = 0.0, high_ = 1.0;
};

}  // namespace studio
