// `persona synth` end to end: byte-identical output for a seed, the real readers accept it.
#include <QCryptographicHash>
#include <QtTest>
#include <filesystem>
#include <fstream>
#include <map>

#include "persona/scan/bosphorus.h"
#include "support/test_support.h"

using namespace persona;
using persona::test::runCli;
using persona::test::TempDir;

namespace {
// Relative path → SHA-256 of every file below dir.
std::map<std::string, QByteArray> digest(const std::filesystem::path& dir) {
  std::map<std::string, QByteArray> out;
  for (const auto& e : std::filesystem::recursive_directory_iterator(dir)) {
    if (!e.is_regular_file()) continue;
    QFile f(QString::fromStdString(e.path().string()));
    if (!f.open(QIODevice::ReadOnly)) continue;
    QCryptographicHash h(QCryptographicHash::Sha256);
    h.addData(&f);
    out[std::filesystem::relative(e.path(), dir).string()] = h.result();
  }
  return out;
}
}  // namespace

class TestCliSynth : public QObject {
  Q_OBJECT
 private slots:
  void helpAndUsage() {
    auto r = runCli({"synth", "--help"});
    QCOMPARE(r.exitCode, 0);
    QVERIFY(r.out.contains("--subjects"));
    r = runCli({"synth"});
    QCOMPARE(r.exitCode, 2);
    QVERIFY(r.err.contains("--out"));
    TempDir dir;
    r = runCli({"synth", "--out", QString::fromStdString(dir.path.string()), "--subjects", "0"});
    QCOMPARE(r.exitCode, 2);
    QVERIFY2(r.err.contains("--subjects: must be 1..999"), qPrintable(r.err));
  }
  void writesRealFormatsAndJsonSummary() {
    TempDir dir;
    const auto db = dir.path / "db";
    auto r = runCli({"synth", "--out", QString::fromStdString(db.string()), "--subjects", "1",
                     "--seed", "5", "--json"});
    QCOMPARE(r.exitCode, 0);
    const auto summary = QJsonDocument::fromJson(r.out.toUtf8()).object();
    QCOMPARE(summary["scans"].toInt(), 37);
    QCOMPARE(summary["subjects"].toInt(), 1);
    const ScanListing l = listScans(db);
    QCOMPARE(l.scans.size(), std::size_t(35));
    QCOMPARE(l.skipped.size(), std::size_t(2));  // YR and O
    for (const auto& s : l.scans) {
      QVERIFY(!s.bnt.empty() && !s.lm2.empty() && !s.lm3.empty() && !s.png.empty() &&
              !s.pts.empty());
      const BntGrid g = readBnt(s.bnt);
      QCOMPARE(QString::fromStdString(g.imageName), QString::fromStdString(s.id.stem() + ".png"));
      readLm2(s.lm2);
      readLm3(s.lm3);
    }
    // A second run into the same folder refuses to overwrite without --force.
    r = runCli({"synth", "--out", QString::fromStdString(db.string()), "--subjects", "1"});
    QCOMPARE(r.exitCode, 2);
    QVERIFY(r.err.contains("--force"));
  }
  void sameSeedIsByteIdentical() {
    TempDir dir;
    const auto a = dir.path / "a", b = dir.path / "b", c = dir.path / "c";
    for (const auto& [out, seed] : {std::pair{a, "1"}, std::pair{b, "1"}, std::pair{c, "2"}}) {
      const auto r = runCli({"synth", "--out", QString::fromStdString(out.string()), "--subjects",
                             "12", "--seed", seed, "--quiet"});
      QVERIFY2(r.exitCode == 0, qPrintable(r.err));
    }
    const auto da = digest(a), db = digest(b), dc = digest(c);
    QCOMPARE(da.size(), std::size_t(12 * 37 * 6 + 1));
    QVERIFY(da == db);
    int same = 0;
    for (const auto& [name, hash] : da) same += (dc.count(name) && dc.at(name) == hash) ? 1 : 0;
    QVERIFY2(same == 0, qPrintable(QString("%1 files equal across seeds").arg(same)));
  }
};

QTEST_GUILESS_MAIN(TestCliSynth)
#include "test_cli_synth.moc"
