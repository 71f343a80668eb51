#pragma once
// What a PhotoView shows and edits: a picture and markers on it, in photo pixels (= the
// view's scene coordinates). The review's scan (ScanPhotoPoints) and a track's video frame
// (TrackPhotoPoints) are two of them, so both are corrected with the same widget.
#include <QColor>
#include <QImage>
#include <QObject>
#include <QPointF>
#include <QString>
#include <optional>
#include <vector>

#include "point_ref.h"

namespace studio {

class PhotoPoints : public QObject {
  Q_OBJECT
 public:
  struct Marker {
    PointRef ref;   // invalid: read-only
    int hand = -1;  // read-only markers: an index (the scan's database landmarks)
    QPointF at;
    QColor colour;
    bool corrected = false;
    // Corrected points: the automatic (tracked) position, drawn as a hollow ring joined to
    // the point; its tooltip.
    std::optional<QPointF> ghost;
    QString ghostToolTip;
    QString toolTip;
    std::optional<QPointF> counterpart;  // a line from the marker to here (read-only markers)
  };

  using QObject::QObject;
  // Null when there is nothing to show; the picture may be null while markers exist.
  virtual bool hasContent() const = 0;
  virtual QImage photo() const = 0;
  // The markers; `counterparts`: with the lines of read-only markers to their counterparts.
  virtual std::vector<Marker> markers(bool counterparts) const = 0;
  virtual PointRef selectedPoint() const = 0;
  virtual void selectPoint(PointRef p) = 0;
  // A drag let go at `pixel`; false when refused (the marker goes back).
  virtual bool movePointToPixel(PointRef p, QPointF pixel) = 0;
  // An arrow key: move the point from `at` one step in `direction` (photo pixels).
  virtual void nudge(PointRef p, QPointF at, QPointF direction) {
    movePointToPixel(p, at + direction);
  }

 signals:
  void photoChanged();   // another picture (zoom kept when the user zoomed)
  void pointsChanged();  // same picture, other markers
  void selectedPointChanged(studio::PointRef p);
};

}  // namespace studio
