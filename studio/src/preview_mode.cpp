#include "preview_mode.h"

#include <QComboBox>
#include <QDockWidget>
#include <QFileDialog>
#include <QFileInfo>
#include <QFormLayout>
#include <QHBoxLayout>
#include <QLabel>
#include <QPushButton>
#include <QSettings>
#include <QShortcut>
#include <QSpinBox>
#include <QSplitter>
#include <QStackedWidget>
#include <QStyle>
#include <QTimer>
#include <QToolButton>
#include <QVBoxLayout>

#include "main_window.h"
#include "mode_tabs.h"
#include "persona/track/overlay.h"
#include "preview_panes.h"
#include "preview_session.h"
#include "review_session.h"
#include "task_runner.h"

namespace studio {

namespace {
// A decoded frame as a QImage sharing its pixels (the frame keeps them alive).
QImage imageOf(const VideoFrames::Frame& f) {
  if (!f || f->empty()) return {};
  auto keep = new VideoFrames::Frame(f);
  return QImage(
      f->rgb.data(), f->width, f->height, f->width * 3, QImage::Format_RGB888,
      [](void* p) { delete static_cast<VideoFrames::Frame*>(p); }, keep);
}

// The settings key of a workspace's avatar mesh.
QString avatarKey(const ReviewSession* review) {
  return QStringLiteral("preview/avatar/") +
         QString::fromStdString(review->workspace()->file().string())
             .toUtf8()
             .toBase64(QByteArray::Base64UrlEncoding);
}

QString framesText(const persona::NeutralInfo& n) {
  QStringList frames;
  for (int f : n.frames) frames << QString::number(f);
  if (frames.size() > 6) frames = QStringList{frames.first(), QStringLiteral("…"), frames.last()};
  return QStringLiteral("%1, frame%2 %3")
      .arg(QString::fromStdString(n.rule), n.frames.size() == 1 ? QString() : QStringLiteral("s"),
           frames.join(QLatin1Char(' ')));
}
}  // namespace

PreviewMode::PreviewMode(MainWindow* window)
    : QObject(window), session_(new PreviewSession(window->session(), this)) {
  build(window);
}

void PreviewMode::build(MainWindow* window) {
  ReviewSession* review = window->session();
  page_ = new QWidget;
  page_->setObjectName(QStringLiteral("previewPage"));
  user_ = new FramePane(QStringLiteral("previewUserPane"));
  actor_ = new FramePane(QStringLiteral("previewActorPane"));
  avatar_ = new AvatarView;
  auto* panes = new QSplitter(Qt::Horizontal);
  panes->setObjectName(QStringLiteral("previewSplitter"));
  panes->addWidget(user_);
  panes->addWidget(actor_);
  avatarImage_ = new FramePane(QStringLiteral("previewAvatarImage"));
  avatarStack_ = new QStackedWidget;
  avatarStack_->setObjectName(QStringLiteral("previewAvatarStack"));
  avatarStack_->addWidget(avatar_);
  avatarStack_->addWidget(avatarImage_);
  panes->addWidget(avatarStack_);
  panes->setHandleWidth(5);
  timeline_ = new Timeline(session_);

  // Transport: play/pause, steps, the frame, the driver.
  auto* bar = new QHBoxLayout;
  auto button = [&](const QString& name, const QVariant& look, const QString& tip) {
    auto* b = new QToolButton;
    b->setObjectName(name);
    if (look.typeId() == QMetaType::Int)
      b->setIcon(page_->style()->standardIcon(static_cast<QStyle::StandardPixmap>(look.toInt())));
    else
      b->setText(look.toString());
    b->setToolTip(tip);
    b->setAutoRaise(true);
    bar->addWidget(b);
    return b;
  };
  QToolButton* first = button(QStringLiteral("previewFirst"), int(QStyle::SP_MediaSkipBackward),
                              tr("First frame (Home)"));
  QToolButton* back = button(QStringLiteral("previewBack"), int(QStyle::SP_MediaSeekBackward),
                             tr("Previous frame (← or ,)"));
  play_ = button(QStringLiteral("previewPlay"), int(QStyle::SP_MediaPlay),
                 tr("Play / pause at the video's rate (Space)"));
  QToolButton* fwd = button(QStringLiteral("previewForward"), int(QStyle::SP_MediaSeekForward),
                            tr("Next frame (→ or .)"));
  QToolButton* last = button(QStringLiteral("previewLast"), int(QStyle::SP_MediaSkipForward),
                             tr("Last frame (End)"));
  frameLabel_ = new QLabel;
  frameLabel_->setObjectName(QStringLiteral("previewFrameLabel"));
  bar->addWidget(frameLabel_);
  bar->addStretch(1);
  bar->addWidget(new QLabel(tr("Avatar driven by")));
  driver_ = new QComboBox;
  driver_->setObjectName(QStringLiteral("previewDriverBox"));
  driver_->addItem(tr("the Persona"));
  driver_->addItem(tr("the user's own mask"));
  driver_->setToolTip(
      tr("The Persona's chosen masks (the style transfer) or the user's own "
         "masks K_U (U toggles)"));
  bar->addWidget(driver_);
  auto* resetView = button(QStringLiteral("previewResetView"), tr("Reset view"),
                           tr("The avatar from the front (r on the avatar)"));

  auto* layout = new QVBoxLayout(page_);
  layout->setContentsMargins(4, 4, 4, 4);
  layout->addWidget(panes, 1);
  layout->addWidget(timeline_);
  layout->addLayout(bar);

  connect(first, &QToolButton::clicked, session_,
          [this] { session_->step(-session_->position()); });
  connect(last, &QToolButton::clicked, session_,
          [this] { session_->step(session_->frameCount()); });
  connect(back, &QToolButton::clicked, session_, [this] { session_->step(-1); });
  connect(fwd, &QToolButton::clicked, session_, [this] { session_->step(1); });
  connect(play_, &QToolButton::clicked, session_, &PreviewSession::togglePlaying);
  connect(resetView, &QToolButton::clicked, avatar_, &AvatarView::resetView);
  connect(driver_, qOverload<int>(&QComboBox::currentIndexChanged), session_, [this](int i) {
    session_->setDriver(i == 1 ? PreviewSession::Driver::UserMask
                               : PreviewSession::Driver::Persona);
  });
  connect(session_, &PreviewSession::playingChanged, this, [this](bool on) {
    setSoftwareAvatar(on);
    play_->setIcon(page_->style()->standardIcon(on ? QStyle::SP_MediaPause : QStyle::SP_MediaPlay));
  });
  // Keys of video tools: Space, arrows and , . step, Shift+arrows a second, Home / End,
  // Page Up / Down the previous / next keyframe, U the driver.
  auto key = [this](const QKeySequence& k, const std::function<void()>& f) {
    auto* s = new QShortcut(k, page_);
    s->setContext(Qt::WidgetWithChildrenShortcut);
    connect(s, &QShortcut::activated, this, f);
  };
  key(Qt::Key_Space, [this] { session_->togglePlaying(); });
  for (auto k : {Qt::Key_Right, Qt::Key_Period}) key(k, [this] { session_->step(1); });
  for (auto k : {Qt::Key_Left, Qt::Key_Comma}) key(k, [this] { session_->step(-1); });
  const auto second = [this] { return std::max(1, static_cast<int>(session_->fps() + 0.5)); };
  key(Qt::SHIFT | Qt::Key_Right, [this, second] { session_->step(second()); });
  key(Qt::SHIFT | Qt::Key_Left, [this, second] { session_->step(-second()); });
  key(Qt::Key_Home, [this] { session_->step(-session_->position()); });
  key(Qt::Key_End, [this] { session_->step(session_->frameCount()); });
  key(Qt::Key_PageDown,
      [this] { session_->step(session_->keyframeAfter() - session_->position()); });
  key(Qt::Key_PageUp,
      [this] { session_->step(session_->keyframeBefore() - session_->position()); });
  key(Qt::Key_U, [this] { driver_->setCurrentIndex(1 - driver_->currentIndex()); });
  page_->setFocusPolicy(Qt::StrongFocus);

  // Inputs dock: the keyframes to preview, what they were resolved to, export.
  auto* inputs = new QWidget;
  auto* form = new QVBoxLayout(inputs);
  keyframes_ = new QComboBox;
  keyframes_->setObjectName(QStringLiteral("previewKeyframesBox"));
  keyframes_->setToolTip(tr("The workspace's keyframes files (persona drive outputs)"));
  auto* open = new QPushButton(tr("Preview"));
  open->setObjectName(QStringLiteral("previewOpenButton"));
  auto* add = new QPushButton(tr("Add keyframes…"));
  auto* row = new QHBoxLayout;
  row->addWidget(keyframes_, 1);
  row->addWidget(open);
  form->addWidget(new QLabel(tr("Keyframes")));
  form->addLayout(row);
  form->addWidget(add);
  inputs_ = new QLabel;
  inputs_->setObjectName(QStringLiteral("previewInputsLabel"));
  inputs_->setWordWrap(true);
  inputs_->setTextInteractionFlags(Qt::TextSelectableByMouse);
  form->addWidget(inputs_);
  auto* avatarButton = new QPushButton(tr("Avatar…"));
  avatarButton->setToolTip(
      tr("Another avatar mesh (its .binding.json beside it); the default "
         "avatar otherwise"));
  form->addWidget(avatarButton);
  auto* exportButton = new QPushButton(tr("Export preview video…"));
  exportButton->setObjectName(QStringLiteral("previewExportButton"));
  exportButton->setToolTip(tr("persona preview: the side-by-side video, as a background job"));
  form->addWidget(exportButton);
  form->addStretch(1);
  connect(open, &QPushButton::clicked, this, [this] {
    if (keyframes_->currentIndex() >= 0) session_->load(keyframes_->currentData().toString());
  });
  connect(add, &QPushButton::clicked, this, [this, review] {
    const QString f = QFileDialog::getOpenFileName(page_, tr("Add keyframes"), QString(),
                                                   tr("Keyframes (*.json)"));
    if (!f.isEmpty() && review->addSource(persona::SourceKind::Keyframes, f)) fillKeyframes();
  });
  connect(avatarButton, &QPushButton::clicked, this, [this] {
    const QString f = QFileDialog::getOpenFileName(page_, tr("Avatar mesh"), QString(),
                                                   tr("Meshes (*.ply *.obj *.off *.stl)"));
    if (f.isEmpty()) return;
    session_->setAvatarMesh(f);
    // Remembered per workspace (the workspace has no source kind for avatars).
    if (session_->review()->hasWorkspace()) QSettings().setValue(avatarKey(session_->review()), f);
    if (session_->isLoaded()) session_->load(session_->inputs()->keyframesFile);
  });
  connect(exportButton, &QPushButton::clicked, this, [this] {
    if (!session_->isLoaded()) return;
    const QString f =
        QFileDialog::getSaveFileName(page_, tr("Export preview video"),
                                     QFileInfo(session_->inputs()->keyframesFile).absolutePath() +
                                         QStringLiteral("/preview.mp4"),
                                     tr("Videos (*.mp4 *.avi *.mov *.mkv)"));
    if (!f.isEmpty()) exportTo(f);
  });

  // Neutral frames dock: the actor's (the Persona's rule and frames) and the user's (the
  // keyframes'), and driving again with another user neutral frame.
  auto* neutral = new QWidget;
  auto* nf = new QFormLayout(neutral);
  actorNeutral_ = new QLabel;
  actorNeutral_->setObjectName(QStringLiteral("previewActorNeutral"));
  userNeutral_ = new QLabel;
  userNeutral_->setObjectName(QStringLiteral("previewUserNeutral"));
  actorNeutralImage_ = new QLabel;
  userNeutralImage_ = new QLabel;
  for (auto* l : {actorNeutral_, userNeutral_}) l->setWordWrap(true);
  nf->addRow(tr("Actor"), actorNeutral_);
  nf->addRow(QString(), actorNeutralImage_);
  nf->addRow(tr("User"), userNeutral_);
  nf->addRow(QString(), userNeutralImage_);
  neutralFrame_ = new QSpinBox;
  neutralFrame_->setObjectName(QStringLiteral("previewNeutralFrame"));
  neutralFrame_->setToolTip(tr("A video frame of the user to take as the neutral"));
  auto* useCurrent = new QPushButton(tr("Current frame"));
  auto* redrive = new QPushButton(tr("Drive again"));
  redrive->setObjectName(QStringLiteral("previewRedriveButton"));
  redrive->setToolTip(
      tr("persona drive --neutral N as a background job: classification and "
         "keyframes against this neutral, added to the workspace"));
  auto* nrow = new QHBoxLayout;
  nrow->addWidget(neutralFrame_);
  nrow->addWidget(useCurrent);
  nf->addRow(tr("New user neutral"), nrow);
  nf->addRow(QString(), redrive);
  connect(useCurrent, &QPushButton::clicked, this,
          [this] { neutralFrame_->setValue(session_->videoFrame()); });
  connect(redrive, &QPushButton::clicked, this,
          [this] { session_->redriveWithNeutral(neutralFrame_->value()); });

  auto dock = [window](const QString& title, const QString& name, QWidget* w) {
    auto* d = new QDockWidget(title, window);
    d->setObjectName(name);
    d->setWidget(w);
    window->addDockWidget(Qt::RightDockWidgetArea, d);
    return d;
  };
  QDockWidget* inputsDock = dock(tr("Preview inputs"), QStringLiteral("previewInputsDock"), inputs);
  QDockWidget* neutralDock =
      dock(tr("Neutral frames"), QStringLiteral("previewNeutralDock"), neutral);
  window->modes()->addMode(page_, tr("Preview"), QStringLiteral("previewMode"),
                           {inputsDock, neutralDock});

  connect(review, &ReviewSession::workspaceChanged, this, [this, review] {
    session_->setAvatarMesh(review->hasWorkspace() ? QSettings().value(avatarKey(review)).toString()
                                                   : QString());
    fillKeyframes();
  });
  connect(session_, &PreviewSession::keyframesAdded, this, &PreviewMode::fillKeyframes);
  connect(session_, &PreviewSession::loaded, this, [this] {
    const auto* in = session_->inputs();
    avatar_->setAvatar(in->avatar.avatar);
    shownUser_ = shownActor_ = shownAvatar_ = shownDriver_ = counted_ = -1;
    const int i = keyframes_->findData(in->keyframesFile);
    if (i >= 0) keyframes_->setCurrentIndex(i);
    showInputs();
    showNeutrals();
    refresh();
  });
  connect(session_, &PreviewSession::positionChanged, this, [this] { refresh(); });
  connect(session_, &PreviewSession::driverChanged, this, [this] {
    driver_->setCurrentIndex(session_->driver() == PreviewSession::Driver::UserMask ? 1 : 0);
    refresh();
  });
  // Frames arrive from the decoder: draw them when they do.
  poll_ = new QTimer(this);
  poll_->setInterval(10);
  connect(poll_, &QTimer::timeout, this, [this] {
    if (session_->isLoaded() && page_->isVisible()) refresh();
  });
  poll_->start();
  fillKeyframes();
}

void PreviewMode::fillKeyframes() {
  const QString current = keyframes_->currentData().toString();
  keyframes_->clear();
  for (const QString& f : session_->keyframesFiles())
    keyframes_->addItem(QFileInfo(f).fileName(), f);
  const int i = keyframes_->findData(current);
  if (i >= 0) keyframes_->setCurrentIndex(i);
}

void PreviewMode::showInputs() {
  const auto* in = session_->inputs();
  int tracked = 0;
  for (const auto& f : in->keyframes.frames) tracked += f.tracked;
  inputs_->setText(
      tr("<b>Persona</b> %1<br><b>User track</b> %2<br><b>User video</b> %3<br>"
         "<b>Actor video</b> %4<br><b>Avatar</b> %5<br>%6 frames, %7 tracked, "
         "%8 keyframes (match %9), %10 fps")
          .arg(QFileInfo(in->personaFile).fileName(), QFileInfo(in->trackFile).fileName(),
               QFileInfo(in->userVideo).fileName(), QFileInfo(in->actorVideo).fileName(),
               QFileInfo(QString::fromStdString(in->avatar.meshPath)).fileName())
          .arg(in->keyframes.frames.size())
          .arg(tracked)
          .arg(in->keyframes.keyframeCount())
          .arg(QString::fromStdString(std::string(toString(in->keyframes.match))))
          .arg(session_->fps(), 0, 'g', 4));
  inputs_->setToolTip(
      QStringList{in->keyframesFile, in->personaFile, in->trackFile, in->userVideo, in->actorVideo}
          .join(QLatin1Char('\n')));
}

void PreviewMode::showNeutrals() {
  const auto* in = session_->inputs();
  actorNeutralImage_->clear();
  userNeutralImage_->clear();
  actorNeutral_->setText(framesText(in->persona.neutral));
  userNeutral_->setText(framesText(in->keyframes.neutral));
  const int last = in->keyframes.frames.empty() ? 0 : in->keyframes.frames.back().index;
  neutralFrame_->setRange(0, last);
  if (!in->keyframes.neutral.frames.empty())
    neutralFrame_->setValue(in->keyframes.neutral.frames[0]);
}

bool PreviewMode::refresh(int ms) {
  if (!session_->isLoaded()) return false;
  const auto* in = session_->inputs();
  const int position = session_->position(), frame = session_->videoFrame();
  frameLabel_->setText(
      tr("frame %1 of %2 · %3 s")
          .arg(frame)
          .arg(in->keyframes.frames.empty() ? 0 : in->keyframes.frames.back().index)
          .arg(in->keyframes.frames[static_cast<std::size_t>(position)].time, 0, 'f', 2));
  bool complete = true;
  // User: the decoded frame with the track's landmarks (the engine's overlay) and classes.
  if (shownUser_ != position) {
    VideoFrames::Frame f =
        ms > 0 ? session_->userFrames()->wait(frame, ms) : session_->userFrames()->get(frame);
    if (f) {
      auto drawn = std::make_shared<persona::RgbImage>(*f);
      persona::drawTrackFrame(*drawn, in->track, frame);
      QList<QColor> colours;
      const auto* d = session_->drivenFrame();
      for (std::size_t k = 0; k < in->keyframes.components.size(); ++k)
        colours << (d->tracked && d->components[k].matched()
                        ? classColour(d->components[k].matchedClass)
                        : QColor(200, 200, 200));
      user_->show(imageOf(drawn), tr("user  frame %1").arg(frame), session_->componentTexts(),
                  colours);
      shownUser_ = position;
    } else {
      complete = false;
    }
  }
  // Actor: the chosen mask's source frame, its class and MHD.
  const auto* p = session_->planFrame();
  if (shownActor_ != position) {
    if (p->actorFrame < 0) {
      actor_->show({}, tr("actor: no keyframe"), {}, {});
      shownActor_ = position;
    } else if (VideoFrames::Frame f =
                   session_->actorFrames()
                       ? (ms > 0 ? session_->actorFrames()->wait(p->actorFrame, ms)
                                 : session_->actorFrames()->get(p->actorFrame))
                       : nullptr) {
      const auto& c = in->keyframes.frames[static_cast<std::size_t>(p->actorKeyframe)]
                          .components[in->plan.lead];
      actor_->show(
          imageOf(f),
          tr("actor  frame %1%2").arg(p->actorFrame).arg(p->actorHeld ? tr(" (held)") : QString()),
          {QStringLiteral("%1: %2").arg(
               QString::fromStdString(in->keyframes.components[in->plan.lead]),
               QString::fromStdString(p->actorClass)),
           tr("MHD %1 mm%2")
               .arg(c.distance, 0, 'f', 2)
               .arg(c.fallback ? tr(" (fallback)") : QString())},
          {classColour(p->actorClass), QColor(220, 220, 220)});
      shownActor_ = position;
    } else {
      complete = false;
    }
  }
  // Avatar: deformed on demand by the driver's mask.
  const int driver = static_cast<int>(session_->driver());
  if (shownAvatar_ != position || shownDriver_ != driver) {
    if (softwareAvatar()) {
      const qreal r = avatarImage_->devicePixelRatioF();
      const int side =
          static_cast<int>(std::min(avatarImage_->width(), avatarImage_->height()) * r);
      const persona::RgbImage& img = session_->avatarImage(side, side);
      avatarImage_->show(
          QImage(img.rgb.data(), img.width, img.height, img.width * 3, QImage::Format_RGB888)
              .copy(),
          tr("avatar (%1)").arg(driver ? tr("the user's own mask") : tr("Persona")), {}, {});
      avatarImage_->repaint();
    } else {
      avatar_->setVertices(session_->avatarVertices());
      avatar_->renderWidget()->repaint();
    }
    shownAvatar_ = position;
    shownDriver_ = driver;
  }
  // The neutral frames' pictures, once decoded.
  auto thumbnail = [](QLabel* label, VideoFrames* frames, const std::vector<int>& neutral) {
    if (!frames || neutral.empty() || label->pixmap().isNull() == false) return;
    const VideoFrames::Frame f = frames->get(neutral[neutral.size() / 2]);
    if (f)
      label->setPixmap(
          QPixmap::fromImage(imageOf(f).scaledToHeight(120, Qt::SmoothTransformation)));
  };
  thumbnail(actorNeutralImage_, session_->actorFrames(), in->persona.neutral.frames);
  thumbnail(userNeutralImage_, session_->userNeutralFrames(), in->keyframes.neutral.frames);
  const bool all = complete && shownUser_ == position && shownActor_ == position;
  if (all && counted_ != position) {
    ++drawn_;
    counted_ = position;
  }
  return all;
}

void PreviewMode::setSoftwareAvatar(bool on) {
  if (on == softwareAvatar()) return;
  avatarStack_->setCurrentWidget(on ? static_cast<QWidget*>(avatarImage_) : avatar_);
  shownAvatar_ = -1;  // draw it again in the pane now shown
  refresh();
}

bool PreviewMode::softwareAvatar() const { return avatarStack_->currentWidget() == avatarImage_; }

bool PreviewMode::exportTo(const QString& out) {
  // As `persona preview`; with the user's own mask beside the Persona's when that drives.
  persona::avatar::PreviewOptions o;
  o.compareUserMask = session_->driver() == PreviewSession::Driver::UserMask;
  return session_->exportPreview(out, o);
}

}  // namespace studio
