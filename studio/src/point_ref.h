#pragma once
// Names one editable point of a scan: an iBUG landmark or a contour point.
#include <QMetaType>

namespace studio {

enum class PointKind { Landmark, Contour };

struct PointRef {
  PointKind kind = PointKind::Landmark;
  int index = -1;
  bool valid() const { return index >= 0; }
  bool operator==(const PointRef&) const = default;
};

}  // namespace studio

Q_DECLARE_METATYPE(studio::PointRef)
