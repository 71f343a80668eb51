#pragma once
// What every GUI test of the studio shares: where its screenshots for people go, and its
// main(): no user settings (a temporary XDG_CONFIG_HOME), the X platform unless told
// otherwise, the studio's organisation and the test's application name for QSettings.
#include <QApplication>
#include <QString>
#include <QTemporaryDir>
#include <QtTest>

namespace persona::test {
inline const QString kStudioScreenshots =
    QStringLiteral(PERSONA_BINARY_DIR "/tests/studio-screenshots");
}  // namespace persona::test

#define PERSONA_STUDIO_TEST_MAIN(TestClass, applicationName)                               \
  int main(int argc, char** argv) {                                                        \
    QTemporaryDir config;                                                                  \
    qputenv("XDG_CONFIG_HOME", config.path().toUtf8()); /* no user settings */             \
    if (qEnvironmentVariableIsEmpty("QT_QPA_PLATFORM")) qputenv("QT_QPA_PLATFORM", "xcb"); \
    QApplication app(argc, argv);                                                          \
    QApplication::setOrganizationName("Persona");                                          \
    QApplication::setApplicationName(applicationName);                                     \
    TestClass t;                                                                           \
    return QTest::qExec(&t, argc, argv);                                                   \
  }
