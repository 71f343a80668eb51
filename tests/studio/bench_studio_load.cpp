// Prints how long the studio takes to load and show a ~40,000-point scan: the engine's
// loadScanView (reading .bnt, photo and landmark files, building the look-up trees and the
// holes) and the whole selectScan → first rendered 3D frame + photo view.
// Run under X (e.g. xvfb-run -a build/bin/bench_studio_load). Goal: < 0.5 s. Not a test.
#include <QApplication>
#include <QElapsedTimer>
#include <QSignalSpy>
#include <QTemporaryDir>
#include <QtTest>
#include <cstdio>

#include "main_window.h"
#include "persona/scan/bosphorus.h"
#include "persona/synth/generator.h"
#include "persona/workspace/scan_view.h"
#include "review_session.h"
#include "scene_view.h"

int main(int argc, char** argv) {
  if (qEnvironmentVariableIsEmpty("QT_QPA_PLATFORM")) qputenv("QT_QPA_PLATFORM", "xcb");
  QTemporaryDir tmp;
  qputenv("XDG_CONFIG_HOME", (tmp.path() + "/config").toUtf8());
  QApplication app(argc, argv);
  const std::filesystem::path root = tmp.path().toStdString();
  // One synthetic subject from the project's generator, cells a little finer than its
  // default so that a scan has about 40,000 surface points.
  persona::SynthOptions o;
  o.subjects = 1;
  o.seed = 3;
  o.cellSize = 0.75;
  o.excludedScans = false;
  persona::generateDatabase(root / "db", o);

  studio::MainWindow w;
  w.resize(1600, 950);
  w.show();
  if (!QTest::qWaitForWindowExposed(&w)) {
    std::fprintf(stderr, "bench_studio_load: no window (is an X server running?)\n");
    return 3;
  }
  auto* s = w.session();
  QSignalSpy rows(s, &studio::ReviewSession::rowsChanged);
  if (!w.createWorkspace(QString::fromStdString((root / "bench.persona-ws").string()),
                         QString::fromStdString((root / "db").string()), QString()) ||
      !rows.wait(30000) || s->rows().empty()) {
    std::fprintf(stderr, "bench_studio_load: could not open the benchmark database\n");
    return 3;
  }
  w.sceneView()->renderImage();  // the GL context exists before timing

  const auto files = s->rows().front().files;
  double engineBest = 1e9;
  for (int k = 0; k < 3; ++k) {
    QElapsedTimer t;
    t.start();
    const auto v = persona::loadScanView(files, {});
    engineBest = std::min(engineBest, t.nsecsElapsed() / 1e6);
    if (k == 0)
      std::printf("scan %s: %zu grid cells, %zu surface points, %zu holes\n",
                  files.id.stem().c_str(), v.grid.size(), v.valid.size(), v.holes.size());
  }
  std::vector<double> shown;
  for (int row = 0; row < std::min(12, static_cast<int>(s->rows().size())); ++row) {
    QElapsedTimer t;
    t.start();
    s->selectScan(row);
    w.sceneView()->renderImage();   // renders the new frame synchronously
    QApplication::processEvents();  // photo view and panels repaint
    shown.push_back(t.nsecsElapsed() / 1e6);
  }
  std::sort(shown.begin(), shown.end());
  std::printf("engine loadScanView: %.1f ms (best of 3)\n", engineBest);
  std::printf(
      "select scan to first frame shown: median %.1f ms, worst %.1f ms over %zu scans (goal < 500 "
      "ms)\n",
      shown[shown.size() / 2], shown.back(), shown.size());
  return 0;
}
