// persona export through the CLI: a Persona and keyframes made by build and drive on
// parametric subjects (as test_cli_persona), exported as .gltf and .glb (both morph modes,
// checked by the Khronos glTF-Validator and by their accessor counts), as an MPEG-4 FAP file
// read back here, and as CSV (the same bytes as drive --csv); bad input leaves nothing behind.
#include <QtTest>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <set>
#include <sstream>
#include <tuple>

#include "common/subject_frames.h"
#include "persona/avatar/avatar.h"
#include "persona/avatar/default_avatar.h"
#include "persona/core/files.h"
#include "persona/core/pts.h"
#include "persona/learn/synthetic.h"
#include "persona/prep/work_folder.h"
#include "support/subject_track.h"
#include "support/test_support.h"

using namespace persona;
namespace fs = std::filesystem;
using persona::test::q;
using persona::test::runCli;
using persona::test::runProgram;

namespace {
// The JSON of a written .gltf or .glb (the GLB's first chunk).
nlohmann::json gltfJson(const fs::path& file) {
  const std::string bytes = readBinaryFile(file);
  if (file.extension() == ".gltf") return nlohmann::json::parse(bytes);
  std::uint32_t chunk = 0;
  std::memcpy(&chunk, bytes.data() + 12, 4);
  return nlohmann::json::parse(bytes.substr(20, chunk));
}

// The FAP file's tokens per non-comment line.
std::vector<std::vector<std::string>> fapLines(const fs::path& file) {
  std::vector<std::vector<std::string>> out;
  std::istringstream in(readTextFile(file));
  std::string line;
  while (std::getline(in, line)) {
    if (line.empty() || line[0] == '#') continue;
    std::istringstream words(line);
    std::vector<std::string> w;
    for (std::string s; words >> s;) w.push_back(s);
    out.push_back(w);
  }
  return out;
}

std::vector<fs::path> filesIn(const fs::path& dir) {
  std::vector<fs::path> out;
  for (const auto& e : fs::directory_iterator(dir)) out.push_back(e.path().filename());
  std::sort(out.begin(), out.end());
  return out;
}
}  // namespace

class TestCliExport : public QObject {
  Q_OBJECT
  persona::test::TempDir tmp_;
  fs::path persona_, keys_, csv_;

  fs::path importSubject(const std::vector<ScanResult>& scans, int subject, const std::string& name,
                         int hold) {
    return persona::test::importSubjectTrack(scans, subject, tmp_.path, name, hold);
  }

  // The glTF-Validator's report of a file (tests/gltf-validator, installed by npm ci).
  nlohmann::json validate(const fs::path& file) {
    const QString script = QStringLiteral(PERSONA_SOURCE_DIR "/tests/gltf-validator/validate.js");
    if (!fs::exists(PERSONA_SOURCE_DIR "/tests/gltf-validator/node_modules/gltf-validator"))
      qFatal(
          "the glTF-Validator is not installed: run npm ci in tests/gltf-validator "
          "(packaging/build.sh does)");
    const auto r = runProgram("node", {script, q(file)});
    if (r.exitCode != 0) qWarning("validator: %s", qPrintable(r.err));
    return r.exitCode == 0 ? nlohmann::json::parse(r.out.toStdString()) : nlohmann::json();
  }

 private slots:
  void initTestCase() {
    SyntheticLandmarkOptions so;
    so.subjects = 10;
    so.magnitude = 1.5;
    so.fullMask = true;
    const std::vector<ScanResult> scans = syntheticLandmarkResults(so);
    const WorkFolder work(tmp_.path / "work");
    for (const auto& s : scans) {
      ensureDirectory(work.scanFile(s.id).parent_path());
      writeScanResult(work.scanFile(s.id), s);
    }
    const fs::path model = tmp_.path / "model.json";
    auto r = runCli({"train", "--work", q(tmp_.path / "work"), "--out", q(model), "--restarts", "1",
                     "--max-epochs", "200", "--seed", "3", "--quiet"});
    QVERIFY2(r.exitCode == 0, qPrintable(r.err));
    const auto test = nlohmann::json::parse(readTextFile(model))["provenance"]["test_subjects"];
    QVERIFY(test.size() >= 2);
    const fs::path actor =
        importSubject(scans, std::stoi(test[0].get<std::string>().substr(2)), "actor", 1);
    const fs::path user =
        importSubject(scans, std::stoi(test[1].get<std::string>().substr(2)), "user", 30);
    persona_ = tmp_.path / "actor.persona.json";
    r = runCli({"build", "--model", q(model), "--track", q(actor), "--out", q(persona_),
                "--neutral", "0"});
    QVERIFY2(r.exitCode == 0, qPrintable(r.err));
    keys_ = tmp_.path / "user.keyframes.json";
    csv_ = tmp_.path / "user.csv";
    r = runCli({"drive", "--model", q(model), "--persona", q(persona_), "--track", q(user), "--out",
                q(keys_), "--csv", q(csv_), "--blend", "3"});
    QVERIFY2(r.exitCode == 0, qPrintable(r.err));
  }

  void gltfPassesTheValidator() {
    const auto k = nlohmann::json::parse(readTextFile(keys_));
    const int frames = k["user"]["frames"].get<int>();
    QVERIFY(k["keyframe_count"].get<int>() > 0);
    const fs::path out = tmp_.path / "gltf";
    fs::create_directories(out);
    for (const std::string morph : {"persona-masks", "per-frame"})
      for (const std::string ext : {"gltf", "glb"}) {
        const fs::path file = out / (morph + "." + ext);
        const auto r = runCli({"export", "--persona", q(persona_), "--keyframes", q(keys_),
                               "--format", QString::fromStdString(ext), "--out", q(file), "--morph",
                               QString::fromStdString(morph), "--json"});
        QVERIFY2(r.exitCode == 0, qPrintable(r.err));
        const auto s = nlohmann::json::parse(r.out.toStdString());
        QCOMPARE(s["mesh"]["vertices"].get<int>(), 95);
        const int targets = s["targets"].get<int>();
        if (morph == "per-frame") QCOMPARE(targets, frames);
        QVERIFY(targets > 0);

        const nlohmann::json report = validate(file);
        QVERIFY2(report.contains("issues"), qPrintable(QString::fromStdString(file.string())));
        QVERIFY2(report["issues"]["numErrors"].get<int>() == 0,
                 qPrintable(QString::fromStdString(report["issues"]["messages"].dump())));
        QCOMPARE(report["info"]["animationCount"].get<int>(), 1);

        // Accessor counts: the mesh's vertices and triangles, per target 95 displacements,
        // one animation key per frame with one weight per target.
        const nlohmann::json j = gltfJson(file);
        const auto& acc = j["accessors"];
        const auto& prim = j["meshes"][0]["primitives"][0];
        QCOMPARE(acc[prim["attributes"]["POSITION"].get<int>()]["count"].get<int>(), 95);
        QCOMPARE(acc[prim["indices"].get<int>()]["count"].get<int>(),
                 3 * s["mesh"]["triangles"].get<int>());
        QCOMPARE(static_cast<int>(prim["targets"].size()), targets);
        for (const auto& t : prim["targets"])
          QCOMPARE(acc[t["POSITION"].get<int>()]["count"].get<int>(), 95);
        const auto& sampler = j["animations"][0]["samplers"][0];
        QCOMPARE(acc[sampler["input"].get<int>()]["count"].get<int>(), frames);
        QCOMPARE(acc[sampler["output"].get<int>()]["count"].get<int>(), frames * targets);
      }
  }

  // The default avatar as the mesh: the validator accepts it, and the accessors hold the
  // avatar's vertices and triangles and, per Persona-mask target, a displacement per vertex.
  void avatarGltfPassesTheValidator() {
    const fs::path file = tmp_.path / "avatar.glb";
    const auto r = runCli({"export", "--persona", q(persona_), "--keyframes", q(keys_), "--out",
                           q(file), "--mesh", "avatar", "--json"});
    QVERIFY2(r.exitCode == 0, qPrintable(r.err));
    const auto s = nlohmann::json::parse(r.out.toStdString());
    const int vertices = s["mesh"]["vertices"].get<int>();
    QVERIFY2(vertices > 10000, "the default avatar, not the 95-vertex mask");
    const nlohmann::json report = validate(file);
    QVERIFY2(report["issues"]["numErrors"].get<int>() == 0,
             qPrintable(QString::fromStdString(report["issues"]["messages"].dump())));
    const nlohmann::json j = gltfJson(file);
    const auto& acc = j["accessors"];
    const auto& prim = j["meshes"][0]["primitives"][0];
    QCOMPARE(acc[prim["attributes"]["POSITION"].get<int>()]["count"].get<int>(), vertices);
    QCOMPARE(acc[prim["indices"].get<int>()]["count"].get<int>(),
             3 * s["mesh"]["triangles"].get<int>());
    QCOMPARE(static_cast<int>(prim["targets"].size()), s["targets"].get<int>());
    for (const auto& t : prim["targets"])
      QCOMPARE(acc[t["POSITION"].get<int>()]["count"].get<int>(), vertices);
  }

  // The default avatar exported as .glb (and .gltf) reads back as an avatar: the same
  // vertices (to float precision; glTF's metres become mm again) and triangles, so the default
  // binding fits it.
  void avatarGlbReadsBackAsAvatar() {
    const fs::path mesh = fs::path(PERSONA_SOURCE_DIR) / "resources" / "avatars" / "default.ply";
    const avatar::Avatar original = avatar::loadAvatar(mesh);
    for (const std::string ext : {"glb", "gltf"}) {
      const fs::path file = tmp_.path / ("avatar-rt." + ext);
      const auto r = runCli({"export", "--persona", q(persona_), "--keyframes", q(keys_), "--out",
                             q(file), "--mesh", "avatar", "--quiet"});
      QVERIFY2(r.exitCode == 0, qPrintable(r.err));
      const avatar::Avatar back = avatar::loadAvatar(file);
      QCOMPARE(back.vertexCount(), original.vertexCount());
      QCOMPARE(back.triangles.rows(), original.triangles.rows());
      QVERIFY(back.triangles == original.triangles);
      const double worst = (back.vertices - original.vertices).rowwise().norm().maxCoeff();
      QVERIFY2(worst < 1e-6 * original.size(), qPrintable(QString::number(worst)));
      avatar::checkBinding(back, avatar::readBinding(avatar::bindingPathFor(mesh)), "default");
    }
  }

  // three.js's GLTFLoader (tests/gltf-three, npm three) loads the avatar exports of both
  // containers and modes: one mesh of the avatar's vertices, one morph target per Persona mask
  // the keyframes use (every mask with --all-masks) or per frame, an animation of one
  // weights track with one time per frame.
  void exportsLoadInThreeJs() {
    if (!fs::exists(PERSONA_SOURCE_DIR "/tests/gltf-three/node_modules/three"))
      qFatal("three.js is not installed: run npm ci in tests/gltf-three (packaging/build.sh does)");
    const auto k = nlohmann::json::parse(readTextFile(keys_));
    const int frames = k["user"]["frames"].get<int>();
    std::set<std::tuple<std::string, std::string, int>> used;
    for (const auto& key : k["keyframes"])
      for (const auto& c : key["components"])
        if (c["mask_index"].get<int>() >= 0)
          used.insert(std::make_tuple(c["component"].get<std::string>(),
                                      c["matched_class"].get<std::string>(),
                                      c["mask_index"].get<int>()));
    auto r = runCli({"persona-info", q(persona_), "--json"});
    QVERIFY2(r.exitCode == 0, qPrintable(r.err));
    int masks = 0;
    const auto info = nlohmann::json::parse(r.out.toStdString());
    for (const auto& c : info["components"])
      for (const auto& cl : c["classes"]) masks += cl["masks"].get<int>();
    qInfo("keyframes use %zu of the Persona's %d masks; %d frames", used.size(), masks, frames);
    // A coarse avatar keeps the per-frame files small.
    const fs::path av = tmp_.path / "three";
    r = runCli({"avatar-make", "--out", q(av), "--name", "coarse", "--step", "4", "--json"});
    QVERIFY2(r.exitCode == 0, qPrintable(r.err));
    const int vertices = nlohmann::json::parse(r.out.toStdString())["vertices"].get<int>();
    struct Case {
      std::string morph;
      bool all;
      int targets;
    };
    for (const Case& c : {Case{"persona-masks", false, static_cast<int>(used.size())},
                          Case{"persona-masks", true, masks}, Case{"per-frame", false, frames}})
      for (const std::string ext : {"glb", "gltf"}) {
        const fs::path file = av / (c.morph + (c.all ? "-all." : ".") + ext);
        QStringList args{"export",
                         "--persona",
                         q(persona_),
                         "--keyframes",
                         q(keys_),
                         "--out",
                         q(file),
                         "--mesh",
                         "avatar",
                         "--avatar",
                         q(av / "coarse.ply"),
                         "--morph",
                         QString::fromStdString(c.morph),
                         "--quiet"};
        if (c.all) args << "--all-masks";
        r = runCli(args);
        QVERIFY2(r.exitCode == 0, qPrintable(r.err));
        const auto t = runProgram(
            "node", {QStringLiteral(PERSONA_SOURCE_DIR "/tests/gltf-three/load.mjs"), q(file)});
        QVERIFY2(t.exitCode == 0, qPrintable(t.err));
        const auto j = nlohmann::json::parse(t.out.toStdString());
        const QString what = QString::fromStdString(file.filename().string());
        QVERIFY2(j["meshes"].size() == 1, qPrintable(what));
        const auto& m = j["meshes"][0];
        QCOMPARE(m["vertices"].get<int>(), vertices);
        QVERIFY2(m["morph_targets"].get<int>() == c.targets,
                 qPrintable(what + ": " + QString::number(m["morph_targets"].get<int>()) +
                            " morph targets, expected " + QString::number(c.targets)));
        QCOMPARE(static_cast<int>(m["morph_target_names"].size()), c.targets);
        QCOMPARE(j["animations"].size(), std::size_t(1));
        const auto& tracks = j["animations"][0]["tracks"];
        QCOMPARE(tracks.size(), std::size_t(1));
        QCOMPARE(tracks[0]["times"].get<int>(), frames);
        QCOMPARE(tracks[0]["values"].get<int>(), frames * c.targets);
      }
  }

  void fapReadsBack() {
    // Without blending, a keyframe's dense face holds its components' chosen masks.
    const fs::path file = tmp_.path / "user.fap";
    const auto r = runCli(
        {"export", "--persona", q(persona_), "--keyframes", q(keys_), "--out", q(file), "--json"});
    QVERIFY2(r.exitCode == 0, qPrintable(r.err));
    const auto s = nlohmann::json::parse(r.out.toStdString());
    const auto k = nlohmann::json::parse(readTextFile(keys_));
    const auto p = nlohmann::json::parse(readTextFile(persona_));
    const auto lines = fapLines(file);
    const int frames = k["user"]["frames"].get<int>();
    QCOMPARE(lines[0][0], std::string("2.1"));
    QCOMPARE(std::stod(lines[0][2]), 30.0);
    QCOMPARE(std::stoi(lines[0][3]), frames);
    QCOMPARE(static_cast<int>(lines.size()), 1 + 2 * frames);
    // The flags: FAP 3 (open_jaw) and 31 (raise_l_i_eyebrow) are given; FAP 1, 2 are not.
    const auto& flags = lines[1];
    QCOMPARE(flags.size(), std::size_t(68));
    QVERIFY(flags[0] == "0" && flags[1] == "0" && flags[2] == "1" && flags[30] == "1");
    std::vector<int> given;
    for (int n = 1; n <= 68; ++n)
      if (flags[static_cast<std::size_t>(n - 1)] == "1") given.push_back(n);
    QCOMPARE(given.size(), s["faps"].size());
    auto valueOf = [&](const std::vector<std::string>& line, int fap) {
      const auto at = std::find(given.begin(), given.end(), fap) - given.begin();
      return std::stoi(line[static_cast<std::size_t>(at + 1)]);
    };
    // FAPUs from the neutral mask, MPEG-4's definitions on its vertices (mm).
    const auto& n = p["neutral"]["mask"];
    auto y = [](const nlohmann::json& m, int v) { return m[v][1].get<double>(); };
    const double mns0 = y(n, 33) - y(n, 62);  // 9.15.y − 2.2.y
    double ens0 = -y(n, 33);                  // 3.5.y (left eye centre) − 9.15.y
    for (int v = 42; v < 48; ++v) ens0 += y(n, v) / 6;
    QVERIFY(std::abs(s["fapu"]["MNS0"].get<double>() - mns0) < 1e-9);
    QVERIFY(std::abs(s["fapu"]["ENS0"].get<double>() - ens0) < 1e-9);
    int checked = 0, moving = 0;
    for (const auto& key : k["keyframes"]) {
      const int frame = key["frame"].get<int>();
      std::size_t row = 0;
      while (row < k["frames"].size() && k["frames"][row]["frame"].get<int>() != frame) ++row;
      const auto& values = lines[2 + 2 * row];  // after the header and the frame's flags
      QCOMPARE(std::stoi(values[0]), frame);
      for (const auto& c : key["components"]) {
        const auto& m = c["mask"];
        if (c["component"] == "mouth") {
          // open_jaw: the chin (2.1, vertex 8) down, in MNS0/1024.
          const double expect = -(y(m, 8) - y(n, 8)) / (mns0 / 1024);
          QVERIFY2(
              std::abs(valueOf(values, 3) - expect) <= 0.5 + 1e-6,
              qPrintable(
                  QString("frame %1: %2 vs %3").arg(frame).arg(valueOf(values, 3)).arg(expect)));
          ++checked;
          moving += std::abs(expect) >= 2;
        }
        if (c["component"] == "left_brow") {
          // raise_l_i_eyebrow: the left inner brow (4.1, vertex 22) up, in ENS0/1024.
          const double expect = (y(m, 22) - y(n, 22)) / (ens0 / 1024);
          QVERIFY(std::abs(valueOf(values, 31) - expect) <= 0.5 + 1e-6);
          ++checked;
          moving += std::abs(expect) >= 2;
        }
      }
    }
    QVERIFY(checked > 0);
    QVERIFY(moving > 0);  // keyframes away from the neutral were among them
  }

  void csvIsDrivesCsv() {
    const fs::path file = tmp_.path / "export.csv";
    const auto r = runCli({"export", "--persona", q(persona_), "--keyframes", q(keys_), "--format",
                           "csv", "--out", q(file), "--blend", "3"});
    QVERIFY2(r.exitCode == 0, qPrintable(r.err));
    QVERIFY(readBinaryFile(file) == readBinaryFile(csv_));
  }

  void badInput() {
    const fs::path dir = tmp_.path / "bad";
    fs::create_directories(dir);
    const fs::path out = dir / "out.glb";
    writeFileAtomic(out, "the previous file");
    // Keyframes driven from another Persona: the same one pruned harder.
    const fs::path pruned = dir / "pruned.persona.json";
    auto r = runCli({"prune", q(persona_), "--l3", "0.5", "--out", q(pruned)});
    QVERIFY2(r.exitCode == 0, qPrintable(r.err));
    r = runCli({"export", "--persona", q(pruned), "--keyframes", q(keys_), "--out", q(out)});
    QCOMPARE(r.exitCode, 3);
    QVERIFY2(r.err.contains("another Persona") && r.err.contains("user.keyframes.json") &&
                 r.err.count('\n') == 1,
             qPrintable(r.err));
    // Truncated keyframes.
    const std::string text = readTextFile(keys_);
    writeFileAtomic(dir / "cut.keyframes.json", text.substr(0, text.size() / 2));
    r = runCli({"export", "--persona", q(persona_), "--keyframes", q(dir / "cut.keyframes.json"),
                "--out", q(out)});
    QCOMPARE(r.exitCode, 3);
    QVERIFY2(r.err.contains("cut.keyframes.json") && r.err.contains("truncated") &&
                 r.err.count('\n') == 1,
             qPrintable(r.err));
    QVERIFY(readTextFile(out) == "the previous file");
    // An output that cannot be written (its folder is a file).
    r = runCli(
        {"export", "--persona", q(persona_), "--keyframes", q(keys_), "--out", q(out / "x.fap")});
    QCOMPARE(r.exitCode, 3);
    QVERIFY2(r.err.count('\n') == 1 && r.err.contains("x.fap"), qPrintable(r.err));
    // Bad options.
    r = runCli(
        {"export", "--persona", q(persona_), "--keyframes", q(keys_), "--out", q(dir / "x.obj")});
    QCOMPARE(r.exitCode, 2);
    r = runCli({"export", "--persona", q(persona_), "--keyframes", q(keys_), "--out",
                q(dir / "x.glb"), "--mesh", "teapot"});
    QCOMPARE(r.exitCode, 2);
    r = runCli({"export", "--persona", q(persona_), "--keyframes", q(keys_), "--out",
                q(dir / "x.glb"), "--morph", "bones"});
    QCOMPARE(r.exitCode, 2);
    // Nothing half-written: only the files made above are in the folder.
    QCOMPARE(filesIn(dir),
             (std::vector<fs::path>{"cut.keyframes.json", "out.glb", "pruned.persona.json"}));
    QVERIFY(readTextFile(out) == "the previous file");
  }
};

QTEST_GUILESS_MAIN(TestCliExport)
#include "test_cli_export.moc"
