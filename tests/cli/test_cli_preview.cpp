// persona preview, avatar-make / avatar-bind / avatar-render on the command line. A Persona
// built from one synthetic performance (rendered to video) is driven by another; the preview
// frames are written to build/tests/preview/ for a person to look at and compared with a
// committed baseline; a frame that is no keyframe of a component names its class. Bad input:
// keyframes of another Persona, an unreadable user video.
#include <QtTest>
#include <filesystem>
#include <map>
#include <nlohmann/json.hpp>
#include <set>

#include "persona/core/files.h"
#include "persona/core/image.h"
#include "persona/learn/synthetic.h"
#include "persona/prep/work_folder.h"
#include "support/preview_fixture.h"
#include "support/test_support.h"

using namespace persona;
namespace fs = std::filesystem;
using persona::test::q;
using persona::test::runCli;

namespace {
const fs::path kOut = fs::path(PERSONA_BINARY_DIR) / "tests" / "preview";
const fs::path kBaseline = fs::path(PERSONA_TEST_DATA) / "preview" / "baseline_000040.png";

// Mean and spread of a rectangle's grey values.
void stats(const RgbImage& im, int x0, int y0, int w, int h, double& mean, double& sd) {
  double s = 0, s2 = 0;
  for (int y = y0; y < y0 + h; ++y)
    for (int x = x0; x < x0 + w; ++x) {
      const auto* p = im.pixel(x, y);
      const double g = (p[0] + p[1] + p[2]) / 3.0;
      s += g;
      s2 += g * g;
    }
  const double n = double(w) * h;
  mean = s / n;
  sd = std::sqrt(std::max(0.0, s2 / n - mean * mean));
}

RgbImage crop(const RgbImage& im, int x0, int y0, int w, int h) {
  RgbImage out;
  out.width = w;
  out.height = h;
  out.rgb.resize(std::size_t(w) * h * 3);
  for (int y = 0; y < h; ++y)
    std::copy_n(im.pixel(x0, y0 + y), std::size_t(w) * 3, out.rgb.data() + std::size_t(y) * w * 3);
  return out;
}

// Near-white pixels (label text) in the top band of a pane.
int whiteInBand(const RgbImage& im, int x0, int w) {
  int n = 0;
  for (int y = 4; y < 20; ++y)
    for (int x = x0; x < x0 + w; ++x) {
      const auto* p = im.pixel(x, y);
      n += p[0] > 230 && p[1] > 230 && p[2] > 230;
    }
  return n;
}
}  // namespace

class TestCliPreview : public QObject {
  Q_OBJECT
  persona::test::TempDir tmp_;
  fs::path model_, persona_, keyframes_;

  fs::path p(const std::string& name) const { return tmp_.path / name; }

 private slots:
  void initTestCase() {
    // The same inputs as the studio's preview tests (support/preview_fixture.h).
    persona::test::PreviewFixture fx;
    QString error;
    QVERIFY2(persona::test::makePreviewFixture(tmp_.path, fx, error), qPrintable(error));
    model_ = fx.model;
    persona_ = fx.persona;
    keyframes_ = fx.keyframes;
  }

  void help() {
    const auto r = runCli({"preview", "--help"});
    QCOMPARE(r.exitCode, 0);
    QVERIFY(r.out.contains("--compare-user-mask") && r.out.contains("--avatar-only"));
  }

  void previewFramesForAPerson() {
    fs::remove_all(kOut);
    const auto r = runCli({"preview", "--persona", q(persona_), "--keyframes", q(keyframes_),
                           "--user-video", q(p("user.avi")), "--out", q(kOut), "--frames", "40-40",
                           "--height", "240", "--json"});
    QVERIFY2(r.exitCode == 0, qPrintable(r.err));
    const auto j = nlohmann::json::parse(r.out.toStdString());
    QCOMPARE(j["frames_written"].get<int>(), 1);
    QVERIFY(j["keyframes"].get<int>() > 0);
    const RgbImage im = readImage(kOut / "frame_000040.png");
    QCOMPARE(im.width, j["width"].get<int>());
    // Panes: user and actor videos are 480 × 600 (→ 192 × 240), the avatar 240 × 240.
    const int paneW = 192, avatarX = 2 * paneW;
    const struct {
      const char* name;
      int x, w;
    } panes[] = {{"user", 0, paneW}, {"actor", paneW, paneW}, {"avatar", avatarX, 240}};
    for (const auto& pane : panes) {
      double mean = 0, sd = 0;
      stats(im, pane.x, 24, pane.w, 200, mean, sd);
      QVERIFY2(sd > 12.0, qPrintable(QString("%1 pane is blank (sd %2)").arg(pane.name).arg(sd)));
      QVERIFY2(whiteInBand(im, pane.x, pane.w) > 20,
               qPrintable(QString("%1 pane has no label").arg(pane.name)));
      writePng(kOut / (std::string(pane.name) + "_000040.png"), crop(im, pane.x, 0, pane.w, 240));
    }
    // The same as the committed baseline, at a tolerance (video decoding, float rounding).
    QVERIFY2(fs::exists(kBaseline), "baseline missing: copy build/tests/preview/frame_000040.png");
    const RgbImage base = readImage(kBaseline);
    QCOMPARE(base.width, im.width);
    QCOMPARE(base.height, im.height);
    double diff = 0;
    int far = 0;
    for (std::size_t i = 0; i < im.rgb.size(); ++i) {
      const int d = std::abs(int(im.rgb[i]) - int(base.rgb[i]));
      diff += d;
      far += d > 60;
    }
    diff /= double(im.rgb.size());
    QVERIFY2(diff < 6.0 && far < int(im.rgb.size() / 50),
             qPrintable(
                 QString("mean difference %1, %2 values off by more than 60").arg(diff).arg(far)));
  }

  // On a frame that is no keyframe of a component, the user pane still names the user's class
  // for it: the same frame drawn from keyframes whose class there is blanked differs, and only
  // in that component's label row (the frame is written to build/tests/preview/ as well).
  void userClassesOnFramesThatAreNoKeyframes() {
    auto k = nlohmann::json::parse(readTextFile(keyframes_));
    std::map<int, std::set<std::string>> matched;  // frame → components with a keyframe
    for (const auto& key : k["keyframes"])
      for (const auto& c : key["components"])
        if (c["mask_index"].get<int>() >= 0)
          matched[key["frame"].get<int>()].insert(c["component"].get<std::string>());
    int frame = -1;
    std::size_t row = 0;
    for (auto& f : k["frames"]) {
      if (!f["tracked"].get<bool>() || f["frame"].get<int>() < 10) continue;
      for (std::size_t c = 0; c < f["classes"].size() && frame < 0; ++c)
        if (!f["classes"][c].get<std::string>().empty() &&
            !matched[f["frame"].get<int>()].count(k["components"][c].get<std::string>())) {
          frame = f["frame"].get<int>();
          row = c;
          f["classes"][c] = "";  // the blanked copy
        }
      if (frame >= 0) break;
    }
    QVERIFY2(frame >= 0, "the drive has no labelled component without a keyframe");
    writeFileAtomic(p("blanked.keyframes.json"), k.dump());
    const QString range = QString("%1-%1").arg(frame);
    const fs::path mine = kOut / "no_keyframe", blanked = p("blanked");
    for (const auto& [keys, dir] :
         {std::pair{keyframes_, mine}, {p("blanked.keyframes.json"), blanked}}) {
      const auto r = runCli({"preview", "--persona", q(persona_), "--keyframes", q(keys),
                             "--user-video", q(p("user.avi")), "--out", q(dir), "--frames", range,
                             "--height", "240", "--quiet"});
      QVERIFY2(r.exitCode == 0, qPrintable(r.err));
    }
    char name[32];
    std::snprintf(name, sizeof name, "frame_%06d.png", frame);
    const RgbImage a = readImage(mine / name), b = readImage(blanked / name);
    QCOMPARE(a.width, b.width);
    // Label rows: baseline y = 34 + 16 k in the user pane (x < 192); text and outline reach
    // from 13 px above it to 5 px below.
    const int top = 34 + 16 * static_cast<int>(row) - 16, bottom = top + 23;
    int inRow = 0, elsewhere = 0;
    for (int y = 0; y < a.height; ++y)
      for (int x = 0; x < a.width; ++x) {
        const auto *pa = a.pixel(x, y), *pb = b.pixel(x, y);
        const bool differs =
            std::abs(pa[0] - pb[0]) + std::abs(pa[1] - pb[1]) + std::abs(pa[2] - pb[2]) > 30;
        (y >= top && y < bottom && x < 192 ? inRow : elsewhere) += differs;
      }
    qInfo("frame %d, component %zu: %d pixels of its label row differ, %d elsewhere", frame, row,
          inRow, elsewhere);
    QVERIFY(inRow > 30);
    QCOMPARE(elsewhere, 0);
  }

  void videoAvatarOnlyAndCompare() {
    auto r = runCli({"preview", "--persona", q(persona_), "--keyframes", q(keyframes_),
                     "--user-video", q(p("user.avi")), "--out", q(p("prev.mp4")), "--frames",
                     "30-34", "--height", "128", "--compare-user-mask", "--json"});
    QVERIFY2(r.exitCode == 0, qPrintable(r.err));
    auto j = nlohmann::json::parse(r.out.toStdString());
    QCOMPARE(j["frames_written"].get<int>(), 5);
    QCOMPARE(j["width"].get<int>(), 2 * 102 + 2 * 128);
    QVERIFY(fs::file_size(p("prev.mp4")) > 1000);
    r = runCli({"preview", "--persona", q(persona_), "--keyframes", q(keyframes_), "--user-video",
                q(p("user.avi")), "--out", q(p("only")), "--frames", "30-31", "--height", "128",
                "--avatar-only", "--json"});
    QVERIFY2(r.exitCode == 0, qPrintable(r.err));
    j = nlohmann::json::parse(r.out.toStdString());
    QCOMPARE(j["width"].get<int>(), 128);
    QVERIFY(fs::exists(p("only") / "frame_000031.png"));
  }

  void keyframesOfAnotherPersona() {
    const fs::path other = p("other.persona.json");
    auto r = runCli({"build", "--model", q(model_), "--track", q(p("user.track.json")), "--out",
                     q(other), "--quiet"});
    QVERIFY2(r.exitCode == 0, qPrintable(r.err));
    r = runCli({"preview", "--persona", q(other), "--keyframes", q(keyframes_), "--user-video",
                q(p("user.avi")), "--out", q(p("bad.mp4"))});
    QCOMPARE(r.exitCode, 3);
    QVERIFY2(r.err.contains("driven from another Persona") && r.err.contains("other.persona.json"),
             qPrintable(r.err));
    QCOMPARE(r.err.trimmed().count('\n'), 0);
    QVERIFY(!fs::exists(p("bad.mp4")));
  }

  void unreadableUserVideo() {
    writeFileAtomic(p("broken.avi"), "not a video at all");
    auto r = runCli({"preview", "--persona", q(persona_), "--keyframes", q(keyframes_),
                     "--user-video", q(p("broken.avi")), "--out", q(p("bad2.mp4"))});
    QCOMPARE(r.exitCode, 3);
    QVERIFY2(r.err.contains("broken.avi"), qPrintable(r.err));
    QCOMPARE(r.err.trimmed().count('\n'), 0);
    QVERIFY(!fs::exists(p("bad2.mp4")));
    for (const auto& e : fs::directory_iterator(tmp_.path))
      QVERIFY2(e.path().filename().string().find("bad2") == std::string::npos,
               qPrintable(QString::fromStdString(e.path().string())));
  }

  void avatarCommands() {
    auto r =
        runCli({"avatar-make", "--out", q(p("av")), "--name", "coarse", "--step", "3", "--json"});
    QVERIFY2(r.exitCode == 0, qPrintable(r.err));
    QVERIFY(fs::exists(p("av/coarse.ply")) && fs::exists(p("av/coarse.binding.json")));
    r = runCli({"avatar-render", "--avatar", q(p("av/coarse.ply")), "--out", q(p("av/rest.png")),
                "--size", "128", "--json"});
    QVERIFY2(r.exitCode == 0, qPrintable(r.err));
    QCOMPARE(readImage(p("av/rest.png")).width, 128);
    // A quad mesh: exit 3, one line naming the file, no binding written.
    writeFileAtomic(p("quad.obj"), "v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nf 1 2 3 4\n");
    writeFileAtomic(p("picks.json"),
                    R"({"format": "persona-avatar-points", "version": 1, "points": {}})");
    r = runCli({"avatar-bind", "--mesh", q(p("quad.obj")), "--points", q(p("picks.json")), "--out",
                q(p("quad.binding.json"))});
    QCOMPARE(r.exitCode, 3);
    QVERIFY2(r.err.contains("quad.obj") && r.err.contains("not a triangle mesh"),
             qPrintable(r.err));
    QVERIFY(!fs::exists(p("quad.binding.json")));
  }
};

QTEST_GUILESS_MAIN(TestCliPreview)
#include "test_cli_preview.moc"
