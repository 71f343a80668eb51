// persona-studio [WORKSPACE] [--db DIR [--work DIR]]
// Opens WORKSPACE (or, with --db, creates it on that scan database), else the last one.
#include <QApplication>
#include <QCommandLineParser>
#include <QFileInfo>
#include <QIcon>
#include <QSettings>
#include <cstdio>

#include "main_window.h"

int main(int argc, char** argv) {
  QCommandLineParser cli;
  cli.setApplicationDescription(QStringLiteral("Review and correct preprocessed face scans."));
  const QCommandLineOption help = cli.addHelpOption();
  cli.addPositionalArgument(QStringLiteral("workspace"),
                            QStringLiteral("Workspace file (.persona-ws) to open or create"));
  QCommandLineOption db(QStringLiteral("db"),
                        QStringLiteral("Create the workspace on this scan database folder"),
                        QStringLiteral("DIR"));
  QCommandLineOption work(QStringLiteral("work"),
                          QStringLiteral("Preprocessing work folder for a new workspace"),
                          QStringLiteral("DIR"));
  cli.addOptions({db, work});
  QStringList args;
  for (int i = 0; i < argc; ++i) args << QString::fromLocal8Bit(argv[i]);
  // Parse before the GUI exists so that --help and mistakes work without a display.
  if (!cli.parse(args)) {
    std::fprintf(stderr, "persona-studio: %s\n", qPrintable(cli.errorText()));
    return 2;
  }
  if (cli.isSet(help) || cli.isSet(QStringLiteral("help-all"))) {
    std::printf("%s", qPrintable(cli.helpText().replace(QLatin1String("<executable_name>"),
                                                        QLatin1String("persona-studio"))));
    return 0;
  }

  // VTK renders into a native X11 window: the xcb platform is required (docs/platform.md).
  if (qEnvironmentVariableIsEmpty("QT_QPA_PLATFORM")) qputenv("QT_QPA_PLATFORM", "xcb");
  QApplication app(argc, argv);
  QApplication::setOrganizationName(QStringLiteral("Persona"));
  QApplication::setApplicationName(QStringLiteral("Persona Studio"));
  QApplication::setDesktopFileName(QStringLiteral("persona-studio"));
  QApplication::setWindowIcon(QIcon(QStringLiteral(":/icons/persona-studio.png")));

  studio::MainWindow window;
  window.show();
  const QStringList positional = cli.positionalArguments();
  if (!positional.isEmpty()) {
    if (cli.isSet(db) && !QFileInfo::exists(positional.first()))
      window.createWorkspace(positional.first(), cli.value(db), cli.value(work));
    else
      window.openWorkspace(positional.first());
  } else {
    const QString last = QSettings().value(QStringLiteral("workspace/last")).toString();
    if (!last.isEmpty() && QFileInfo::exists(last)) window.openWorkspace(last);
  }
  return app.exec();
}
