#pragma once
// One workspace edit as a line for people, as the review panel's scan history and the
// workspace-wide history show it: "3. 2026-12-15 04:01:22 landmark 30 (nose_tip):
// 1.0, 2.0, 3.0 → 1.5, 2.0, 3.1 mm (moved 0.5 mm) · ana (undone)". 'number' counts the
// scan's edits from 1.
#include <QString>

#include "persona/workspace/workspace.h"

namespace studio {

QString describeEdit(const persona::Edit& e, int number);
QString formatMm(const persona::Point3& p);  // "x, y, z" with one decimal

}  // namespace studio
