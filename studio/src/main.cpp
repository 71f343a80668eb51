// persona-studio [WORKSPACE] [--db DIR [--work DIR]]
// Opens WORKSPACE (or, with --db, creates it on that scan database), else the last one.
#include <QApplication>
#include <QCommandLineParser>
#include <QFileInfo>
#include <QIcon>
#include <QSettings>

#include "main_window.h"

int main(int argc, char** argv) {
  // VTK renders into a native X11 window: the xcb platform is required (platform.md).
  if (qEnvironmentVariableIsEmpty("QT_QPA_PLATFORM")) qputenv("QT_QPA_PLATFORM", "xcb");
  QApplication app(argc, argv);
  QApplication::setOrganizationName(QStringLiteral("Persona"));
  QApplication::setApplicationName(QStringLiteral("Persona Studio"));
  QApplication::setDesktopFileName(QStringLiteral("persona-studio"));
  QApplication::setWindowIcon(QIcon(QStringLiteral(":/icons/persona-studio.png")));

  QCommandLineParser cli;
  cli.setApplicationDescription(QStringLiteral("Review and correct preprocessed face scans."));
  cli.addHelpOption();
  cli.addPositionalArgument(QStringLiteral("workspace"), QStringLiteral("Workspace file (.persona-ws) to open or create"));
  QCommandLineOption db(QStringLiteral("db"), QStringLiteral("Create the workspace on this scan database folder"), QStringLiteral("DIR"));
  QCommandLineOption work(QStringLiteral("work"), QStringLiteral("Preprocessing work folder for a new workspace"), QStringLiteral("DIR"));
  cli.addOptions({db, work});
  cli.process(app);

  studio::MainWindow window;
  window.show();
  const QStringList args = cli.positionalArguments();
  if (!args.isEmpty()) {
    if (cli.isSet(db) && !QFileInfo::exists(args.first()))
      window.createWorkspace(args.first(), cli.value(db), cli.value(work));
    else
      window.openWorkspace(args.first());
  } else {
    const QString last = QSettings().value(QStringLiteral("workspace/last")).toString();
    if (!last.isEmpty() && QFileInfo::exists(last)) window.openWorkspace(last);
  }
  return app.exec();
}
