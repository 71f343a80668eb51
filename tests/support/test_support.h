#pragma once
// Helpers shared by the test suites: temporary folders, error expectations, running the CLI.
#include <unistd.h>

#include <QJsonDocument>
#include <QJsonObject>
#include <QProcess>
#include <QtTest>
#include <filesystem>
#include <functional>

#include "persona/core/error.h"

namespace persona::test {

// A fresh folder under the system temp dir, removed with its content at scope end.
struct TempDir {
  std::filesystem::path path;
  TempDir() {
    static int counter = 0;
    path = std::filesystem::temp_directory_path() /
           ("persona-test-" + std::to_string(::getpid()) + "-" + std::to_string(counter++));
    std::filesystem::remove_all(path);
    std::filesystem::create_directories(path);
  }
  ~TempDir() {
    std::error_code ec;
    std::filesystem::remove_all(path, ec);
  }
  TempDir(const TempDir&) = delete;
  TempDir& operator=(const TempDir&) = delete;
};

// Fails the test unless fn throws a persona::Error whose one-line message contains the parts.
inline void expectError(const std::function<void()>& fn, const QString& part1,
                        const QString& part2 = {}) {
  try {
    fn();
  } catch (const persona::Error& e) {
    const QString what = QString::fromStdString(e.what());
    QVERIFY2(what.contains(part1), qPrintable(what));
    if (!part2.isEmpty()) QVERIFY2(what.contains(part2), qPrintable(what));
    QVERIFY2(!what.contains('\n'), "error messages are one line");
    return;
  }
  QFAIL(qPrintable("expected a persona::Error containing: " + part1));
}

struct CliResult {
  int exitCode = -1;
  QString out, err;
  // stdout parsed as one JSON object (a --json summary); empty when it is not one.
  QJsonObject json() const { return QJsonDocument::fromJson(out.toUtf8()).object(); }
};

// A path as a command-line argument.
inline QString q(const std::filesystem::path& p) { return QString::fromStdString(p.string()); }

// The persona tool under test: PERSONA_CLI from CTest, or the build folder's.
inline QString cliPath() {
  const QString cli = qEnvironmentVariable("PERSONA_CLI");
  return cli.isEmpty() ? QStringLiteral(PERSONA_BINARY_DIR "/bin/persona") : cli;
}

// Runs `program` with arguments in `env`; exit code -1 if it did not start, crashed or
// timed out (then `err` says which).
inline CliResult runProgram(
    const QString& program, const QStringList& args,
    const QProcessEnvironment& env = QProcessEnvironment::systemEnvironment(),
    int timeoutMs = 600000) {
  QProcess p;
  p.setProcessEnvironment(env);
  p.start(program, args);
  CliResult r;
  if (!p.waitForStarted(10000)) {
    r.err = "could not start " + program;
    return r;
  }
  p.closeWriteChannel();
  if (!p.waitForFinished(timeoutMs)) {
    p.kill();
    p.waitForFinished();
    r.err = "timed out";
    return r;
  }
  r.exitCode = p.exitStatus() == QProcess::NormalExit ? p.exitCode() : -1;
  r.out = QString::fromUtf8(p.readAllStandardOutput());
  r.err = QString::fromUtf8(p.readAllStandardError());
  return r;
}

// Runs the persona tool (cliPath()) with arguments, stdin closed.
inline CliResult runCli(const QStringList& args, int timeoutMs = 600000) {
  return runProgram(cliPath(), args, QProcessEnvironment::systemEnvironment(), timeoutMs);
}

}  // namespace persona::test
