#pragma once
// A studio main window for GUI tests: shown and active (so its window shortcuts fire), on a
// workspace, in one of its modes (a ModeTabs name); its messages are appended to 'log'.
#include <QSize>
#include <QStringList>
#include <QtTest>
#include <memory>

#include "main_window.h"
#include "mode_tabs.h"
#include "review_session.h"

namespace persona::test {
// Null when the window could not be shown or activated, the workspace opened or the mode shown.
inline std::unique_ptr<studio::MainWindow> openStudioWindow(const QString& workspace,
                                                            const QString& mode, QStringList& log,
                                                            const QSize& size = QSize(1600, 950)) {
  auto w = std::make_unique<studio::MainWindow>();
  QObject::connect(w->session(), &studio::ReviewSession::message, w.get(),
                   [&log](int, const QString& text) { log << text; });
  w->resize(size);
  w->show();
  if (!QTest::qWaitForWindowExposed(w.get())) return nullptr;
  w->activateWindow();
  if (!QTest::qWaitForWindowActive(w.get())) return nullptr;
  if (!w->openWorkspace(workspace)) return nullptr;
  if (!w->modes()->showMode(mode)) return nullptr;
  return w;
}
}  // namespace persona::test
