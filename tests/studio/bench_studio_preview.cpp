// Prints the frames per second the studio's Preview mode reaches with its three panes (the
// user frame decoded ahead with landmarks and classes, the actor's source frame, the avatar
// deformed and drawn by VTK): stepping through every frame as fast as it can, and playing at
// the video's rate (frames shown of the frames due). Goal: ≥ 24 frames/s. Not a test.
//   xvfb-run -a -s "-screen 0 1920x1080x24" build/bin/bench_studio_preview [--workspace WS]
//       [--repeat R]
// Without --workspace, a workspace made like the preview tests' (preview_fixture.h: two
// synthetic performances at 10 fps, 480 × 600) in build/tests/preview-bench, made once.
#include <QApplication>
#include <QElapsedTimer>
#include <QTemporaryDir>
#include <QtTest>
#include <cstdio>

#include "main_window.h"
#include "mode_tabs.h"
#include "preview_mode.h"
#include "preview_panes.h"
#include "preview_session.h"
#include "support/preview_fixture.h"

int main(int argc, char** argv) {
  if (qEnvironmentVariableIsEmpty("QT_QPA_PLATFORM")) qputenv("QT_QPA_PLATFORM", "xcb");
  QTemporaryDir config;
  qputenv("XDG_CONFIG_HOME", config.path().toUtf8());
  QApplication app(argc, argv);
  QString workspace;
  int repeat = 5;
  const QStringList args = app.arguments();
  for (int i = 1; i + 1 < args.size(); ++i) {
    if (args[i] == "--workspace")
      workspace = args[++i];
    else if (args[i] == "--repeat")
      repeat = std::max(1, args[++i].toInt());
  }
  if (workspace.isEmpty()) {
    const std::filesystem::path dir = PERSONA_BINARY_DIR "/tests/preview-bench";
    persona::test::PreviewFixture fx;
    fx.workspace = dir / "preview.persona-ws";
    if (!std::filesystem::exists(dir / "user.keyframes.json")) {
      std::printf("making the benchmark's inputs in %s (once)...\n", dir.c_str());
      QString error;
      if (!persona::test::makePreviewFixture(dir, fx, error)) {
        std::fprintf(stderr, "bench_studio_preview: %s\n", qPrintable(error));
        return 3;
      }
    }
    workspace = QString::fromStdString(fx.workspace.string());
  }

  studio::MainWindow w;
  w.resize(1600, 950);
  w.show();
  if (!QTest::qWaitForWindowExposed(&w)) {
    std::fprintf(stderr, "bench_studio_preview: no window (is an X server running?)\n");
    return 3;
  }
  auto* mode = w.findChild<studio::PreviewMode*>();
  studio::PreviewSession* s = mode->session();
  if (!w.openWorkspace(workspace) || s->keyframesFiles().isEmpty()) {
    std::fprintf(stderr, "bench_studio_preview: %s has no keyframes\n", qPrintable(workspace));
    return 3;
  }
  w.modes()->showMode(QStringLiteral("previewMode"));
  QElapsedTimer t;
  t.start();
  if (!s->loadNow(s->keyframesFiles().front())) return 3;
  const double loadSeconds = t.nsecsElapsed() * 1e-9;
  const int n = s->frameCount();
  mode->refresh(5000);
  QApplication::processEvents();
  const auto* in = s->inputs();
  std::printf("%s: %d frames at %.3g fps, user video %dx%d, avatar %d vertices; loaded in %.2f s\n",
              qPrintable(in->keyframesFile), n, s->fps(), s->userFrames()->info().width,
              s->userFrames()->info().height, in->avatar.avatar.vertexCount(), loadSeconds);

  // 1. Every frame in turn as fast as the three panes go (the decoder ahead of them), with the
  // avatar as playback draws it (the engine's renderer) and as a pause shows it (VTK).
  auto pass = [&](bool software, double& seconds) {
    mode->setSoftwareAvatar(software);
    const long before = mode->panesDrawn();
    QElapsedTimer clock;
    clock.start();
    for (int r = 0; r < repeat; ++r)
      for (int i = 0; i < n; ++i) {
        s->setPosition(i);
        mode->refresh(2000);
        QApplication::processEvents();
      }
    seconds = clock.nsecsElapsed() * 1e-9;
    return mode->panesDrawn() - before;
  };
  double vtkSeconds = 0, stepSeconds = 0;
  const long vtkStepped = pass(false, vtkSeconds);
  const long stepped = pass(true, stepSeconds);
  mode->setSoftwareAvatar(false);
  double avatarMs = 0;
  // The avatar pane alone: deform + VTK render.
  double deformMs = 0, uploadMs = 0, renderMs = 0;
  s->blockSignals(true);  // no refresh through positionChanged: only the parts timed
  for (int i = 0; i < n; ++i) {
    s->setPosition(i);
    QElapsedTimer part;
    part.start();
    const auto& v = s->avatarVertices();
    deformMs += part.nsecsElapsed() * 1e-6;
    part.start();
    mode->avatarView()->setVertices(v);
    uploadMs += part.nsecsElapsed() * 1e-6;
    part.start();
    mode->avatarView()->renderWidget()->repaint();
    renderMs += part.nsecsElapsed() * 1e-6;
  }
  avatarMs = (deformMs + uploadMs + renderMs) / std::max(1, n);
  // Drawing alone: the same vertices again (nothing to upload).
  t.start();
  for (int i = 0; i < 10; ++i) mode->avatarView()->renderWidget()->repaint();
  const double drawMs = t.nsecsElapsed() * 1e-6 / 10;
  std::printf("VTK drawing alone (the same vertices again): %.1f ms, pane %dx%d\n", drawMs,
              mode->avatarView()->renderWidget()->width(),
              mode->avatarView()->renderWidget()->height());

  s->blockSignals(false);
  // 2. Playing at the video's rate: the frames shown of the frames due.
  s->setPosition(0);
  mode->refresh(2000);
  const long shownBefore = mode->panesDrawn();
  t.start();
  s->setPlaying(true);
  while (s->playing()) QApplication::processEvents(QEventLoop::AllEvents, 5);
  mode->refresh(2000);
  const double playSeconds = t.nsecsElapsed() * 1e-9;
  const long shown = mode->panesDrawn() - shownBefore;

  const double fps = stepped / stepSeconds;
  std::printf(
      "three panes, every frame as fast as possible, the avatar as playback draws it "
      "(engine renderer): %ld frames in %.2f s = %.1f frames/s (goal >= 24: %s)\n",
      stepped, stepSeconds, fps, fps >= 24 ? "met" : "not met");
  std::printf(
      "the same with the avatar in VTK (as paused, rotatable): %ld frames in %.2f s = "
      "%.1f frames/s\n",
      vtkStepped, vtkSeconds, vtkStepped / vtkSeconds);
  std::printf("avatar pane alone: %.1f ms per frame (deform %.1f, to VTK %.1f, render %.1f)\n",
              avatarMs, deformMs / std::max(1, n), uploadMs / std::max(1, n),
              renderMs / std::max(1, n));
  std::printf(
      "playing at %.3g fps: %ld of %d frames shown in %.2f s (%.1f frames/s; video %.2f s)\n",
      s->fps(), shown + 1, n, playSeconds, (shown + 1) / playSeconds, (n - 1) / s->fps());
  return 0;
}
