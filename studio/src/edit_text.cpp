#include "edit_text.h"

namespace studio {

QString formatMm(const persona::Point3& p) {
  return QStringLiteral("%1, %2, %3")
      .arg(p.x(), 0, 'f', 1)
      .arg(p.y(), 0, 'f', 1)
      .arg(p.z(), 0, 'f', 1);
}

QString describeEdit(const persona::Edit& e, int number) {
  QString at = QString::fromStdString(e.at.substr(0, 19));
  at.replace('T', ' ');
  QString line = QStringLiteral("%1. %2 %3")
                     .arg(number)
                     .arg(at, QString::fromStdString(std::string(persona::toString(e.kind))));
  if (e.point >= 0) {
    line += QStringLiteral(" %1").arg(e.point);
    if (e.kind == persona::EditKind::Landmark)
      line +=
          QStringLiteral(" (%1)").arg(QString::fromStdString(persona::ibug::pointName(e.point)));
    if (e.before)
      line += QStringLiteral(": %1 → %2 mm (moved %3 mm)")
                  .arg(formatMm(*e.before), formatMm(e.value))
                  .arg((e.value - *e.before).norm(), 0, 'f', 1);
    else
      line += QStringLiteral(": → %1 mm").arg(formatMm(e.value));
  }
  if (e.kind == persona::EditKind::Decision)
    line += e.accepted ? QStringLiteral(" accept")
                       : QStringLiteral(" reject: ") + QString::fromStdString(e.text);
  if (e.kind == persona::EditKind::Note) line += ": " + QString::fromStdString(e.text);
  line += QStringLiteral(" · %1").arg(QString::fromStdString(e.author));
  if (e.state != persona::EditState::Active)
    line += QStringLiteral(" (%1)").arg(
        QString::fromStdString(std::string(persona::toString(e.state))));
  return line;
}

}  // namespace studio
