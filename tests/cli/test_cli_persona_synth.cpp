// The whole chain through the CLI on a small synthetic scan database:
// persona synth → prep → train → import (.pts of one subject, each scan a frame) → build →
// persona-info → drive (another subject) → keyframes and CSV.
#include <QtTest>
#include <filesystem>
#include <nlohmann/json.hpp>

#include "persona/core/files.h"
#include "support/test_support.h"

using namespace persona;
namespace fs = std::filesystem;
using persona::test::runCli;

using persona::test::q;

namespace {

// A list of a subject's .pts files, its first neutral scan first.
fs::path ptsList(const fs::path& db, const std::string& subject, const fs::path& out) {
  std::vector<std::string> files;
  for (const auto& e : fs::directory_iterator(db / subject))
    if (e.path().extension() == ".pts") files.push_back(e.path().filename().string());
  std::sort(files.begin(), files.end());
  // List lines name files inside the list's folder (relative names, as the pts importer asks).
  const fs::path dir = fs::relative(db / subject, out.parent_path());
  const std::string neutral = subject + "_N_N_0.pts";
  std::string text = (dir / neutral).string() + "\n";
  for (const auto& f : files)
    if (f != neutral) text += (dir / f).string() + "\n";
  writeFileAtomic(out, text);
  return out;
}
}  // namespace

class TestCliPersonaSynth : public QObject {
  Q_OBJECT
  persona::test::TempDir tmp_;

 private slots:
  void synthToKeyframes() {
    const fs::path db = tmp_.path / "db", work = tmp_.path / "work",
                   model = tmp_.path / "model.json";
    auto r = runCli(
        {"synth", "--out", q(db), "--subjects", "5", "--seed", "7", "--no-excluded", "--quiet"});
    QVERIFY2(r.exitCode == 0, qPrintable(r.err));
    r = runCli({"prep", "--db", q(db), "--out", q(work), "--quiet"});
    QVERIFY2(r.exitCode == 0 || r.exitCode == 1, qPrintable(r.err));
    r = runCli({"train", "--work", q(work), "--out", q(model), "--restarts", "1", "--test-fraction",
                "0", "--quiet"});
    QVERIFY2(r.exitCode == 0, qPrintable(r.err));
    const auto m = nlohmann::json::parse(readTextFile(model));
    QVERIFY(m["depth_samples"].size() > 100);

    const fs::path actor = tmp_.path / "actor.track.json", user = tmp_.path / "user.track.json";
    r = runCli({"import", "--from", "pts", q(ptsList(db, "bs001", tmp_.path / "actor.txt")),
                "--out", q(actor)});
    QVERIFY2(r.exitCode == 0, qPrintable(r.err));
    r = runCli({"import", "--from", "pts", q(ptsList(db, "bs002", tmp_.path / "user.txt")), "--out",
                q(user)});
    QVERIFY2(r.exitCode == 0, qPrintable(r.err));

    const fs::path persona = tmp_.path / "actor.persona.json";
    // Each frame of this track is another scan, not the next instant of a video: smoothing
    // over time (build's default 5 frames) would blend unrelated expressions into neutral-like
    // frames, so it is off here (--smooth 1).
    r = runCli({"build", "--model", q(model), "--track", q(actor), "--out", q(persona), "--neutral",
                "0", "--smooth", "1", "--json"});
    QVERIFY2(r.exitCode == 0, qPrintable(r.err));
    const auto b = nlohmann::json::parse(r.out.toStdString());
    QVERIFY(b["masks"].get<int>() > 20);
    QVERIFY(b["used"].get<int>() > 10);
    r = runCli({"persona-info", q(persona)});
    QVERIFY2(r.exitCode == 0 && r.out.contains("mouth: "), qPrintable(r.out + r.err));

    const fs::path keys = tmp_.path / "user.keyframes.json", csv = tmp_.path / "user.csv";
    r = runCli({"drive", "--model", q(model), "--persona", q(persona), "--track", q(user), "--out",
                q(keys), "--neutral", "0", "--csv", q(csv), "--json"});
    QVERIFY2(r.exitCode == 0, qPrintable(r.err));
    const auto d = nlohmann::json::parse(r.out.toStdString());
    QVERIFY(d["keyframes"].get<int>() > 10);
    const auto k = nlohmann::json::parse(readTextFile(keys));
    QCOMPARE(k["keyframes"].size(), std::size_t(d["keyframes"].get<int>()));
    // Every keyframe traces back to a frame of the actor's track.
    for (const auto& f : k["keyframes"])
      for (const auto& c : f["components"])
        QVERIFY(c["source"]["frame"].get<int>() < b["frames"].get<int>());
    QVERIFY(fs::exists(csv));
  }
};

QTEST_GUILESS_MAIN(TestCliPersonaSynth)
#include "test_cli_persona_synth.moc"
