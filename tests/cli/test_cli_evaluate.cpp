// persona evaluate on the command line: --help, and bad truth files (another script, another
// format) give one error line and exit 3 before any other input is read.
#include <QtTest>

#include "support/test_support.h"

using persona::test::runCli;

class TestCliEvaluate : public QObject {
  Q_OBJECT
  QTemporaryDir dir_;
  QString path(const QString& name) const { return dir_.path() + "/" + name; }

  void script(const QString& name, double apex) {
    QFile f(path(name));
    QVERIFY(f.open(QIODevice::WriteOnly));
    f.write(QStringLiteral(R"({"fps": 10, "events": [{"class": "LFAU_12", "onset": 1.0, )"
                           R"("apex": %1, "offset": 1.6, "end": 1.8}]})")
                .arg(apex)
                .toUtf8());
  }
  void perform(int subject, const QString& scriptFile, const QString& stem) {
    const auto r = runCli({"synth-performance", "--subject", QString::number(subject), "--script",
                           path(scriptFile), "--out-track", path(stem + ".track.json"), "--truth",
                           path(stem + ".truth.json"), "--quiet"});
    QVERIFY2(r.exitCode == 0, qPrintable(r.err));
  }
  QStringList args(const QString& userTruth, const QString& actorTruth) const {
    // Model and Persona are never read: the truth files are checked first.
    return {"evaluate",
            "--model",
            path("user.track.json"),
            "--persona",
            path("user.track.json"),
            "--user-track",
            path("user.track.json"),
            "--user-truth",
            userTruth,
            "--actor-truth",
            actorTruth,
            "--out",
            path("out")};
  }

 private slots:
  void initTestCase() {
    QVERIFY(dir_.isValid());
    script("a.json", 1.2);
    script("b.json", 1.3);
    perform(20, "a.json", "user");
    perform(21, "a.json", "actor");
    perform(22, "b.json", "other");
  }

  void help() {
    const auto r = runCli({"evaluate", "--help"});
    QCOMPARE(r.exitCode, 0);
    QVERIFY(r.out.contains("--actor-truth"));
  }

  void anotherScript() {
    const auto r = runCli(args(path("other.truth.json"), path("actor.truth.json")));
    QCOMPARE(r.exitCode, 3);
    QVERIFY2(r.err.contains("not the same script as") && r.err.contains("events[0] differs"),
             qPrintable(r.err));
    QCOMPARE(r.err.trimmed().count('\n'), 0);
    QVERIFY(!QFile::exists(path("out")));
  }

  void anotherFormat() {
    const auto r = runCli(args(path("user.track.json"), path("actor.truth.json")));
    QCOMPARE(r.exitCode, 3);
    QVERIFY2(r.err.contains("not a performance truth file"), qPrintable(r.err));
    QCOMPARE(r.err.trimmed().count('\n'), 0);
    QVERIFY(!QFile::exists(path("out")));
  }
};

QTEST_GUILESS_MAIN(TestCliEvaluate)
#include "test_cli_evaluate.moc"
