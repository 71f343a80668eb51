#pragma once
// The studio sessions' rule that errors become messages, never throws: runs f; an exception
// becomes onError("WHAT: its message") and false.
#include <QString>
#include <exception>

namespace studio {

template <typename F, typename OnError>
bool runGuarded(const QString& what, F&& f, OnError&& onError) {
  try {
    f();
    return true;
  } catch (const std::exception& e) {
    onError(QStringLiteral("%1: %2").arg(what, QString::fromStdString(e.what())));
    return false;
  }
}

}  // namespace studio
