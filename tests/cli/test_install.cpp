// `cmake --install` into a temporary prefix, then the installed persona run from there: it
// must start, write a synthetic database and track a few frames of a real video through the
// installed face-api plugin (with its npm packages), never the source tree's.
#include <QtTest>
#include <nlohmann/json.hpp>

#include "persona/track/track.h"
#include "support/test_support.h"

using namespace persona;
namespace fs = std::filesystem;
using persona::test::CliResult;
using persona::test::runProgram;

namespace {
const QString kVideo = "/usr/share/doc/opencv-doc/examples/data/Megamind.avi";

QString qs(const fs::path& p) { return QString::fromStdString(p.string()); }

// The environment of a user who set nothing of ours.
QProcessEnvironment cleanEnvironment() {
  QProcessEnvironment env = QProcessEnvironment::systemEnvironment();
  env.remove("PERSONA_PLUGIN_PATH");
  env.remove("PERSONA_CLI");
  return env;
}

QString describe(const CliResult& r) {
  return "exit " + QString::number(r.exitCode) + "; stderr: " + r.err + "; stdout: " + r.out;
}
}  // namespace

class TestInstall : public QObject {
  Q_OBJECT
  persona::test::TempDir tmp_;
  fs::path prefix_;
  QString persona_;

 private slots:
  void initTestCase() {
    prefix_ = tmp_.path / "prefix";
    const CliResult r = runProgram(PERSONA_CMAKE_COMMAND,
                                   {"--install", PERSONA_BINARY_DIR, "--prefix", qs(prefix_)});
    QVERIFY2(r.exitCode == 0, qPrintable(describe(r)));
    persona_ = qs(prefix_ / "bin" / "persona");
  }

  void layoutIsTheUsualOne() {
    const fs::path share = prefix_ / "share";
    for (const fs::path& f :
         {prefix_ / "bin" / "persona", share / "persona" / "plugins" / "faceapi" / "plugin.json",
          share / "persona" / "plugins" / "faceapi" / "tracker.js",
          share / "persona" / "plugins" / "faceapi" / "package-lock.json",
          share / "persona" / "plugins" / "faceapi" / "node_modules" / "@vladmandic" / "face-api" /
              "model" / "face_landmark_68_model.bin",
          share / "persona" / "plugins" / "lib" / "protocol.js",
          share / "persona" / "plugins" / "human" / "plugin.json",
          share / "persona" / "plugins" / "human" / "tracker.js",
          share / "persona" / "plugins" / "human" / "package-lock.json",
          share / "persona" / "plugins" / "human" / "node_modules" / "@vladmandic" / "human" /
              "models" / "facemesh.bin",
          share / "persona" / "masks" / "standard_mask.obj",
          share / "persona" / "masks" / "mean_face_ibug68.txt",
          share / "doc" / "persona-studio" / "README.md"})
      QVERIFY2(fs::is_regular_file(f), qPrintable(qs(f)));
#ifdef PERSONA_INSTALLS_STUDIO
    for (const fs::path& f :
         {prefix_ / "bin" / "persona-studio", share / "applications" / "persona-studio.desktop",
          share / "icons" / "hicolor" / "128x128" / "apps" / "persona-studio.png",
          share / "icons" / "hicolor" / "scalable" / "apps" / "persona-studio.svg",
          share / "mime" / "packages" / "persona-studio.xml"})
      QVERIFY2(fs::is_regular_file(f), qPrintable(qs(f)));
#endif
    // What Node never loads stays out of the package.
    int maps = 0;
    for (const auto& e : fs::recursive_directory_iterator(share / "persona" / "plugins"))
      maps += e.path().extension() == ".map";
    QCOMPARE(maps, 0);
  }

  void installedPersonaRuns() {
    const CliResult help = runProgram(persona_, {"--help"}, cleanEnvironment());
    QVERIFY2(help.exitCode == 0, qPrintable(describe(help)));
    QVERIFY(help.out.contains("synth") && help.out.contains("track"));

    const fs::path db = tmp_.path / "db";
    const CliResult synth = runProgram(
        persona_, {"synth", "--out", qs(db), "--subjects", "1", "--seed", "5", "--json", "-q"},
        cleanEnvironment());
    QVERIFY2(synth.exitCode == 0, qPrintable(describe(synth)));
    const auto j = nlohmann::json::parse(synth.out.toStdString());
    QVERIFY(j.at("scans").get<int>() > 30);
    QVERIFY(fs::is_regular_file(db / "database.json"));
    QVERIFY(fs::is_regular_file(db / "bs000" / "bs000_N_N_0.bnt"));
  }

  void installedPersonaTracksWithTheInstalledPlugin() {
    QVERIFY2(QFile::exists(kVideo),
             "Megamind.avi missing (Debian package opencv-doc, "
             "packaging/install-deps.sh installs it)");
    const fs::path out = tmp_.path / "megamind.track.json";
    const CliResult r = runProgram(
        persona_, {"track", kVideo, "--out", qs(out), "--max-frames", "8", "--json", "-q"},
        cleanEnvironment());
    QVERIFY2(r.exitCode == 0, qPrintable(describe(r)));
    const auto j = nlohmann::json::parse(r.out.toStdString());
    const fs::path used = fs::weakly_canonical(j.at("plugin_dir").get<std::string>());
    const fs::path installed =
        fs::weakly_canonical(prefix_ / "share" / "persona" / "plugins" / "faceapi");
    QCOMPARE(qs(used), qs(installed));
    QCOMPARE(j.at("frames").get<int>(), 8);
    QVERIFY(j.at("complete").get<bool>());
    const Track track = readTrack(out);
    QCOMPARE(track.tracker, std::string("faceapi"));
    QVERIFY(!track.faces.empty());
    QCOMPARE(track.faces[0].frames.size(), std::size_t(8));
    QVERIFY2(track.faces[0].successCount() > 0, "the face-api plugin found no face at all");
  }

  // The search order, as the one-line error for a missing plugin lists it: an installed
  // persona looks at PERSONA_PLUGIN_PATH, then next to itself, and never at the source
  // tree; the build tree's persona also looks at the source tree.
  void searchOrderKeepsTheSourceTreeOutOfSight() {
    const QString source = QStringLiteral(PERSONA_SOURCE_DIR "/plugins");
    const QString installed = qs(prefix_ / "share" / "persona" / "plugins");
    const fs::path extra = tmp_.path / "more-plugins";
    fs::create_directories(extra);
    QProcessEnvironment env = cleanEnvironment();
    env.insert("PERSONA_PLUGIN_PATH", qs(extra));
    const QStringList args = {"track",    kVideo,          "--out", qs(tmp_.path / "none.json"),
                              "--plugin", "no-such-plugin"};

    const CliResult r = runProgram(persona_, args, env);
    QVERIFY2(r.exitCode == 2, qPrintable(describe(r)));
    QVERIFY2(r.err.contains("no tracker plugin named 'no-such-plugin'"), qPrintable(r.err));
    QVERIFY2(r.err.contains("found: faceapi"), qPrintable(r.err));
    const qsizetype atExtra = r.err.indexOf(qs(extra));
    const qsizetype atInstalled = r.err.indexOf(installed);
    QVERIFY2(atExtra >= 0 && atInstalled > atExtra, qPrintable(r.err));
    QVERIFY2(!r.err.contains(source), qPrintable(r.err));

    const CliResult b = runProgram(PERSONA_BINARY_DIR "/bin/persona", args, cleanEnvironment());
    QVERIFY2(b.exitCode == 2, qPrintable(describe(b)));
    QVERIFY2(b.err.contains(source), qPrintable(b.err));
  }
};

QTEST_GUILESS_MAIN(TestInstall)
#include "test_install.moc"
