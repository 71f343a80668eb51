#include "pipeline_panel.h"

#include <QCheckBox>
#include <QComboBox>
#include <QDialog>
#include <QDialogButtonBox>
#include <QDir>
#include <QDockWidget>
#include <QDoubleSpinBox>
#include <QFileDialog>
#include <QFileInfo>
#include <QFormLayout>
#include <QHeaderView>
#include <QLabel>
#include <QLineEdit>
#include <QListWidget>
#include <QMenu>
#include <QMenuBar>
#include <QPlainTextEdit>
#include <QProgressBar>
#include <QPushButton>
#include <QSignalBlocker>
#include <QSlider>
#include <QSpinBox>
#include <QSplitter>
#include <QTimer>
#include <QToolButton>
#include <QTreeWidget>
#include <QVBoxLayout>

#include "face_picker.h"
#include "main_window.h"
#include "review_session.h"
#include "task_runner.h"
#include "training_data.h"

namespace studio {

namespace {
QString qs(const std::string& s) { return QString::fromStdString(s); }

QString kindName(persona::SourceKind k) {
  switch (k) {
    case persona::SourceKind::Model:
      return QObject::tr("Models");
    case persona::SourceKind::Track:
      return QObject::tr("Tracks");
    case persona::SourceKind::Persona:
      return QObject::tr("Personas");
    case persona::SourceKind::Keyframes:
      return QObject::tr("Keyframes");
    default:
      return qs(std::string(persona::toString(k)));
  }
}

// A number field of the Train dialog: named for tests, ranged, stepped, holding 'value'.
QDoubleSpinBox* numberField(const QString& name, double hi, double step, int decimals, double value,
                            const QString& tip, double lo = 0.0) {
  auto* box = new QDoubleSpinBox;
  box->setObjectName(name);
  box->setRange(lo, hi);
  box->setDecimals(decimals);
  box->setSingleStep(step);
  box->setValue(value);
  box->setToolTip(tip);
  return box;
}

// A whole-number field of the Train dialog, likewise.
QSpinBox* countField(const QString& name, int lo, int hi, int value, const QString& tip = {}) {
  auto* box = new QSpinBox;
  box->setObjectName(name);
  box->setRange(lo, hi);
  box->setValue(value);
  box->setToolTip(tip);
  return box;
}

// A file of one kind of the workspace's sources, or typed in.
QComboBox* sourceBox(const QStringList& files, const QString& name) {
  auto* box = new QComboBox;
  box->setObjectName(name);
  box->setEditable(true);
  box->addItems(files);
  box->setMinimumContentsLength(40);
  return box;
}

// OUT beside IN with another ending: "actor.track.json" → "actor.persona.json".
QString beside(const QString& in, const QString& ending) {
  const QFileInfo f(in);
  QString base = f.fileName();
  const int dot = base.indexOf(QLatin1Char('.'));
  if (dot > 0) base = base.left(dot);
  return f.dir().filePath(base + ending);
}

// The output file, following the input chosen in 'input': INPUT_STEM + 'ending' beside it.
QLineEdit* outputBeside(QComboBox* input, const QString& ending) {
  auto* out = new QLineEdit;
  auto follow = [input, out, ending] { out->setText(beside(input->currentText(), ending)); };
  follow();
  QObject::connect(input, &QComboBox::currentTextChanged, out, follow);
  return out;
}

// --face of build and drive: -1, the track's only face.
QSpinBox* faceBox() {
  auto* face = new QSpinBox;
  face->setRange(-1, 999);
  face->setValue(-1);
  face->setSpecialValueText(QObject::tr("the only face"));
  return face;
}

// --neutral of build and drive: a rule, or a frame index typed in.
QComboBox* neutralBox() {
  auto* neutral = new QComboBox;
  neutral->setEditable(true);
  neutral->addItems({QStringLiteral("first-second"), QStringLiteral("auto")});
  neutral->setToolTip(QObject::tr("first-second, auto, or a frame index"));
  return neutral;
}

// A choice among the engine's words for an option (toString() of its values), the default
// first.
template <typename E>
QComboBox* wordsBox(std::initializer_list<E> values, const QString& tip) {
  auto* box = new QComboBox;
  for (E v : values) box->addItem(QString::fromStdString(std::string(persona::toString(v))));
  box->setToolTip(tip);
  return box;
}

// --registration and --shape of build and drive.
QComboBox* registrationBox() {
  return wordsBox(
      {persona::Registration::Image2D, persona::Registration::Pose3D},
      QObject::tr("2d for a frontal video, 3d to frontalise a turning head by its pose"));
}
QComboBox* shapeBox() {
  return wordsBox(
      {persona::ShapeSource::Auto, persona::ShapeSource::Standard, persona::ShapeSource::Motion},
      QObject::tr("Neutral depth of the masks: the face's own shape when its head turns (auto), "
                  "the standard mask's, or insist on the face's own"));
}

// Fills 'd' with the rows and OK / Cancel; true when accepted. The row widgets belong to 'd'
// from then on (read them before 'd' goes).
bool ask(QDialog& d, const QString& title, const QList<QPair<QString, QWidget*>>& rows) {
  d.setWindowTitle(title);
  auto* form = new QFormLayout(&d);
  for (const auto& [label, w] : rows) form->addRow(label, w);
  auto* buttons = new QDialogButtonBox(QDialogButtonBox::Ok | QDialogButtonBox::Cancel);
  QObject::connect(buttons, &QDialogButtonBox::accepted, &d, &QDialog::accept);
  QObject::connect(buttons, &QDialogButtonBox::rejected, &d, &QDialog::reject);
  form->addRow(buttons);
  return d.exec() == QDialog::Accepted;
}
}  // namespace

PipelinePanel::PipelinePanel(MainWindow* window)
    : QWidget(window),
      window_(window),
      pipeline_(new Pipeline(window->session(), this)),
      sources_(new QTreeWidget),
      jobs_(new QListWidget),
      log_(new QPlainTextEdit),
      progress_(new QProgressBar),
      cancel_(new QPushButton(tr("Cancel job"))) {
  setObjectName(QStringLiteral("pipelinePanel"));
  sources_->setObjectName(QStringLiteral("pipelineSources"));
  sources_->setHeaderLabels({tr("Source"), tr("State")});
  sources_->setRootIsDecorated(true);
  sources_->header()->setStretchLastSection(true);
  sources_->setColumnWidth(0, 200);
  jobs_->setObjectName(QStringLiteral("pipelineJobs"));
  log_->setObjectName(QStringLiteral("pipelineJobLog"));
  log_->setReadOnly(true);
  log_->setMaximumBlockCount(2000);
  progress_->setObjectName(QStringLiteral("pipelineProgress"));
  progress_->setRange(0, 1000);
  progress_->setValue(0);
  cancel_->setObjectName(QStringLiteral("pipelineCancel"));
  cancel_->setEnabled(false);

  auto* buttons = new QHBoxLayout;
  auto* layout = new QVBoxLayout(this);
  auto* split = new QSplitter(Qt::Vertical);
  split->addWidget(sources_);
  auto* jobsBox = new QWidget;
  auto* jobsLayout = new QVBoxLayout(jobsBox);
  jobsLayout->setContentsMargins(0, 0, 0, 0);
  jobsLayout->addWidget(new QLabel(tr("Jobs (select one for its log)")));
  jobsLayout->addWidget(jobs_, 1);
  jobsLayout->addWidget(log_, 2);
  split->addWidget(jobsBox);
  layout->addWidget(split, 1);
  buttons->addWidget(progress_, 1);
  buttons->addWidget(cancel_);
  layout->addLayout(buttons);

  // The Pipeline menu goes before Help.
  QMenu* menu = new QMenu(tr("&Pipeline"), window);
  QAction* help = nullptr;
  for (QAction* a : window->menuBar()->actions())
    if (a->text() == tr("&Help")) help = a;
  window->menuBar()->insertMenu(help, menu);
  menu->setObjectName(QStringLiteral("pipelineMenu"));
  auto add = [this, window, menu](const QString& text, const QString& name, auto slot) {
    QAction* a = menu->addAction(text);
    a->setObjectName(name);
    connect(a, &QAction::triggered, this, slot);
    window->addAction(a);
    return a;
  };
  add(tr("&Train model from the work folder…"), QStringLiteral("actionPipelineTrain"),
      &PipelinePanel::trainDialog);
  add(tr("Trac&k a video…"), QStringLiteral("actionPipelineTrack"), &PipelinePanel::trackDialog);
  add(tr("Estimate &neutral of a track…"), QStringLiteral("actionPipelineNeutral"),
      &PipelinePanel::neutralDialog);
  add(tr("&Build Persona…"), QStringLiteral("actionPipelineBuild"), &PipelinePanel::buildDialog);
  add(tr("&Drive Persona with a user's track…"), QStringLiteral("actionPipelineDrive"),
      &PipelinePanel::driveDialog);
  menu->addSeparator();
  QAction* cancel = add(tr("&Cancel job"), QStringLiteral("actionPipelineCancel"),
                        [this] { pipeline_->cancel(); });
  connect(cancel_, &QPushButton::clicked, cancel, &QAction::trigger);

  dock_ = new QDockWidget(tr("Pipeline"), window);
  dock_->setObjectName(QStringLiteral("pipelineDock"));
  dock_->setWidget(this);
  window->addDockWidget(Qt::RightDockWidgetArea, dock_);
  if (auto* review = window->findChild<QDockWidget*>(QStringLiteral("reviewDock")))
    window->tabifyDockWidget(review, dock_);
  // Hidden until asked for (Pipeline ▸ Pipeline) or a job starts, so that the review layout
  // keeps its room on small screens; a remembered layout restores it as the user left it.
  dock_->hide();
  menu->addAction(dock_->toggleViewAction());

  TaskRunner* tasks = pipeline_->tasks();
  connect(tasks, &TaskRunner::started, this, [this] {
    progress_->setValue(0);
    cancel_->setEnabled(true);
    dock_->show();
    dock_->raise();
  });
  connect(tasks, &TaskRunner::progress, this, [this](double f, const QString& m) {
    progress_->setValue(static_cast<int>(f * 1000));
    progress_->setFormat(m.isEmpty() ? QStringLiteral("%p%") : m + QStringLiteral(" %p%"));
  });
  connect(pipeline_, &Pipeline::jobEnded, this, [this] {
    cancel_->setEnabled(false);
    progress_->setFormat(QStringLiteral("%p%"));
  });
  connect(pipeline_, &Pipeline::jobsChanged, this, &PipelinePanel::refreshJobs);
  connect(pipeline_, &Pipeline::jobLogged, this, [this](int id, const QString& line) {
    if (id == shownJob_) log_->appendPlainText(line);
  });
  connect(pipeline_, &Pipeline::sourcesChanged, this, &PipelinePanel::refreshSources);
  connect(jobs_, &QListWidget::currentRowChanged, this, [this](int row) {
    if (row >= 0 && row < jobs_->count()) showJob(jobs_->item(row)->data(Qt::UserRole).toInt());
  });
  refreshSources();
}

QStringList PipelinePanel::files(persona::SourceKind kind) const {
  QStringList out;
  if (const auto* ws = window_->session()->workspace())
    for (const auto& p : ws->sources(kind)) out << qs(p.string());
  return out;
}

void PipelinePanel::refreshSources() {
  sources_->clear();
  std::map<persona::SourceKind, QTreeWidgetItem*> groups;
  for (const auto kind : {persona::SourceKind::Model, persona::SourceKind::Track,
                          persona::SourceKind::Persona, persona::SourceKind::Keyframes}) {
    auto* g = new QTreeWidgetItem(sources_, {kindName(kind), QString()});
    g->setExpanded(true);
    groups[kind] = g;
  }
  for (const PipelineSource& s : pipeline_->sources()) {
    auto* item = new QTreeWidgetItem(groups[s.kind], {QFileInfo(s.path).fileName(), s.state});
    item->setToolTip(0, s.path);
    item->setToolTip(1, s.state);
    if (!s.present) item->setForeground(1, QColor(0xc0, 0x39, 0x2b));
  }
  for (auto& [kind, g] : groups) g->setText(1, QString::number(g->childCount()));
}

void PipelinePanel::refreshJobs() {
  const int keep = shownJob_;
  jobs_->blockSignals(true);
  jobs_->clear();
  for (const PipelineJob& j : pipeline_->jobs()) {
    auto* item = new QListWidgetItem(
        QStringLiteral("%1. %2 — %3").arg(j.id).arg(j.title, toDisplay(j.state)));
    item->setData(Qt::UserRole, j.id);
    item->setForeground(j.state == PipelineJob::Failed      ? QColor(0xc0, 0x39, 0x2b)
                        : j.state == PipelineJob::Cancelled ? QColor(0xb9, 0x77, 0x0e)
                                                            : palette().text().color());
    jobs_->addItem(item);
  }
  jobs_->blockSignals(false);
  // Follow the newest job while it runs; keep a job the user chose otherwise.
  const auto& all = pipeline_->jobs();
  const int show = !all.empty() && all.back().state == PipelineJob::Running ? all.back().id
                   : keep                                                   ? keep
                   : all.empty()                                            ? 0
                                                                            : all.back().id;
  for (int i = 0; i < jobs_->count(); ++i)
    if (jobs_->item(i)->data(Qt::UserRole).toInt() == show) {
      jobs_->blockSignals(true);
      jobs_->setCurrentRow(i);
      jobs_->blockSignals(false);
    }
  if (show != shownJob_) showJob(show);
}

void PipelinePanel::showJob(int id) {
  shownJob_ = id;
  log_->clear();
  if (const PipelineJob* j = pipeline_->job(id)) log_->setPlainText(j->log.join(QLatin1Char('\n')));
}

void PipelinePanel::trainDialog() {
  const QString work = pipeline_->workFolder();
  auto* workBox =
      sourceBox(work.isEmpty() ? QStringList{} : QStringList{work}, QStringLiteral("trainWork"));
  auto* out = new QLineEdit(
      work.isEmpty() ? QString() : QFileInfo(work).dir().filePath(QStringLiteral("model.json")));
  out->setObjectName(QStringLiteral("trainOut"));
  const persona::TrainOptions defaults;
  auto* restarts = countField(QStringLiteral("trainRestarts"), 1, 100, defaults.restarts);
  auto* seed = countField(QStringLiteral("trainSeed"), 0, 1 << 30, static_cast<int>(defaults.seed));
  auto* maxEpochs = countField(QStringLiteral("trainMaxEpochs"), 1, 100000, defaults.maxEpochs,
                               tr("RPROP epochs per restart at most (train --max-epochs)"));
  auto* classifier = new QComboBox;
  classifier->addItems({QStringLiteral("mlp"), QStringLiteral("svm")});
  auto* pcaVariance =
      numberField(QStringLiteral("trainPcaVariance"), 1.0, 0.005, 4, defaults.pcaVariance,
                  tr("Explained variance that chooses each component's PCA dimension (train "
                     "--pca-variance); the tracker study uses 0.995"),
                  0.5);
  auto* augment = countField(
      QStringLiteral("trainAugment"), 0, persona::AugmentOptions::kMaxCopies,
      defaults.augment.copies,
      tr("Augmented copies of each training scan: head rotation, scale and position jitter, "
         "tracker noise (train --augment); for a database whose points come from a tracker"));
  auto* rotation = numberField(
      QStringLiteral("trainAugmentRotation"), persona::AugmentOptions::kMaxRotation, 0.5, 2,
      defaults.augment.rotation,
      tr("Augmentation: sd of the copies' yaw and pitch in degrees, roll half of it (train "
         "--augment-rotation)"));
  auto* noise = numberField(
      QStringLiteral("trainAugmentNoise"), persona::AugmentOptions::kMaxNoise, 0.0005, 4,
      defaults.augment.noise,
      tr("Augmentation: tracker noise sd per coordinate, fraction of the outer-eye distance "
         "(train --augment-noise; the default is face-api's measured still-video jitter)"));
  auto* lipClosure = numberField(
      QStringLiteral("trainLipClosure"), persona::AugmentOptions::kMaxLipClosure, 0.05, 2,
      defaults.augment.lipClosure,
      tr("Augmented copies also have their inner-lip gaps shrunk by up to this fraction, as a "
         "tracker's inner lips stay near closed on open mouths (train --augment-lip-closure; "
         "README, \"Real video\")"));
  // These act on the augmented copies only (the engine refuses a closure without them).
  const auto offerAugmentation = [rotation, noise, lipClosure](int copies) {
    for (QWidget* w : {static_cast<QWidget*>(rotation), static_cast<QWidget*>(noise),
                       static_cast<QWidget*>(lipClosure)})
      w->setEnabled(copies > 0);
  };
  offerAugmentation(augment->value());
  connect(augment, &QSpinBox::valueChanged, this, offerAugmentation);
  auto* mouthNose = new QCheckBox(tr("also the nose base (train --mouth-nose)"));
  mouthNose->setToolTip(
      tr("Tells a nose wrinkle from an upper-lip raise on synthetic performances; lowers "
         "Megamind's mouth agreement, so not the default (README, \"A turning head\")"));
  auto* agreement = numberField(
      QStringLiteral("trainEmotionAgreement"),
      persona::InterpretationThresholds::kMaxEmotionAgreement, 0.1, 2,
      defaults.thresholds.emotionAgreement,
      tr("Score an emotion gains in a component when two other components of the frame read it "
         "(train --emotion-agreement; 0: each component alone, as the thesis)"));
  QDialog d(this);
  d.setObjectName(QStringLiteral("trainDialog"));
  if (!ask(d, tr("Train a model"),
           {{tr("Work folder"), workBox},
            {tr("Model file"), out},
            {tr("Classifier"), classifier},
            {tr("Restarts"), restarts},
            {tr("Seed"), seed},
            {tr("Max epochs"), maxEpochs},
            {tr("PCA variance"), pcaVariance},
            {tr("Augmented copies"), augment},
            {tr("Copies' head rotation"), rotation},
            {tr("Copies' tracker noise"), noise},
            {tr("Inner-lip closure"), lipClosure},
            {tr("Mouth features"), mouthNose},
            {tr("Emotion agreement"), agreement}}))
    return;
  persona::TrainOptions o;
  o.kind = persona::classifierKindFromString(classifier->currentText().toStdString());
  o.restarts = restarts->value();
  o.seed = static_cast<std::uint64_t>(seed->value());
  o.maxEpochs = maxEpochs->value();
  o.pcaVariance = pcaVariance->value();
  o.augment.copies = augment->value();
  if (o.augment.copies > 0) {
    o.augment.rotation = rotation->value();
    o.augment.noise = noise->value();
    o.augment.lipClosure = lipClosure->value();
  }
  o.mouthNose = mouthNose->isChecked();
  o.thresholds.emotionAgreement = agreement->value();
  pipeline_->train(workBox->currentText(), out->text(), reportFolderFor(out->text()), o);
}

void PipelinePanel::trackDialog() {
  QDialog d(this);
  d.setObjectName(QStringLiteral("trackDialog"));
  d.setWindowTitle(tr("Track a video"));
  auto* form = new QFormLayout(&d);
  auto* video = new QLineEdit;
  video->setObjectName(QStringLiteral("trackVideo"));
  const auto videos = files(persona::SourceKind::Video);
  if (!videos.isEmpty()) video->setText(videos.front());
  auto* browse = new QPushButton(tr("Browse…"));
  auto* videoRow = new QHBoxLayout;
  videoRow->addWidget(video, 1);
  videoRow->addWidget(browse);
  auto* out = new QLineEdit;
  out->setObjectName(QStringLiteral("trackOut"));
  auto follow = [video, out] {
    out->setText(beside(video->text(), QStringLiteral(".track.json")));
  };
  follow();
  connect(video, &QLineEdit::textChanged, out, follow);
  connect(browse, &QPushButton::clicked, &d, [&d, video] {
    const QString f = QFileDialog::getOpenFileName(&d, tr("Video"), video->text());
    if (!f.isEmpty()) video->setText(f);
  });
  auto* plugin = new QLineEdit(QString::fromStdString(persona::TrackerChoice{}.name));
  plugin->setObjectName(QStringLiteral("trackPlugin"));
  // persona track --calibration: the track's points through a tracker calibration of the plugin.
  auto* calibration = new QLineEdit;
  calibration->setObjectName(QStringLiteral("trackCalibration"));
  calibration->setPlaceholderText(tr("none: the tracker's own points"));
  calibration->setToolTip(
      tr("A tracker calibration of this plugin (persona calibrate-tracker): the track's points go "
         "through it"));
  auto* whom = new QComboBox;
  whom->setObjectName(QStringLiteral("trackWhom"));
  whom->addItems(
      {tr("the largest face"), tr("every person (one track each)"), tr("the face clicked below")});
  // The frame to pick in: any frame (the face is followed forward and backward from it), by
  // the spin box, the slider (its range is the video's once a detection has read it) or the
  // stepper; moving the slider or stepping detects the faces there after a short pause.
  auto* frame = new QSpinBox;
  frame->setObjectName(QStringLiteral("trackFrame"));
  frame->setRange(0, 1000000);
  frame->setToolTip(
      tr("The frame to click a face in: it is followed from there forward to the "
         "end and backward to the first frame"));
  auto* slider = new QSlider(Qt::Horizontal);
  slider->setObjectName(QStringLiteral("trackFrameSlider"));
  slider->setRange(0, 0);
  slider->setEnabled(false);
  slider->setToolTip(tr("Drag to a frame; its faces are detected when you let go"));
  auto* previous = new QToolButton;
  previous->setObjectName(QStringLiteral("trackFramePrevious"));
  previous->setArrowType(Qt::LeftArrow);
  previous->setToolTip(tr("Previous frame"));
  auto* next = new QToolButton;
  next->setObjectName(QStringLiteral("trackFrameNext"));
  next->setArrowType(Qt::RightArrow);
  next->setToolTip(tr("Next frame"));
  auto* detect = new QPushButton(tr("Detect faces"));
  detect->setObjectName(QStringLiteral("trackDetect"));
  auto* detectRow = new QHBoxLayout;
  detectRow->addWidget(new QLabel(tr("frame")));
  detectRow->addWidget(previous);
  detectRow->addWidget(slider, 1);
  detectRow->addWidget(next);
  detectRow->addWidget(frame);
  detectRow->addWidget(detect);
  auto* picker = new FacePicker;
  auto* chosen = new QLabel(tr("no face chosen"));
  form->addRow(tr("Video"), videoRow);
  form->addRow(tr("Track file"), out);
  form->addRow(tr("Tracker plugin"), plugin);
  form->addRow(tr("Calibration"), calibration);
  form->addRow(tr("Follow"), whom);
  form->addRow(tr("Faces"), detectRow);
  form->addRow(picker);
  form->addRow(chosen);
  auto* buttons = new QDialogButtonBox(QDialogButtonBox::Ok | QDialogButtonBox::Cancel);
  connect(buttons, &QDialogButtonBox::accepted, &d, &QDialog::accept);
  connect(buttons, &QDialogButtonBox::rejected, &d, &QDialog::reject);
  form->addRow(buttons);
  auto tracker = [plugin, calibration] {
    persona::TrackerChoice t;
    t.name = plugin->text().toStdString();
    t.calibration = calibration->text().trimmed().toStdString();
    return t;
  };
  connect(detect, &QPushButton::clicked, &d, [this, video, frame, tracker] {
    pipeline_->detectFaces(video->text(), frame->value(), tracker());
  });
  auto* pause = new QTimer(&d);
  pause->setSingleShot(true);
  pause->setInterval(250);
  connect(pause, &QTimer::timeout, &d, [this, pause, video, frame, tracker] {
    if (pipeline_->busy())
      pause->start();  // the last detection is still running: ask again after it
    else
      pipeline_->detectFaces(video->text(), frame->value(), tracker());
  });
  connect(frame, qOverload<int>(&QSpinBox::valueChanged), slider, [slider](int v) {
    const QSignalBlocker quiet(slider);
    slider->setValue(v);
  });
  connect(slider, &QSlider::valueChanged, frame, &QSpinBox::setValue);
  connect(slider, &QSlider::sliderReleased, pause, qOverload<>(&QTimer::start));
  connect(previous, &QToolButton::clicked, &d, [frame, pause] {
    frame->stepDown();
    pause->start();
  });
  connect(next, &QToolButton::clicked, &d, [frame, pause] {
    frame->stepUp();
    pause->start();
  });
  connect(pipeline_, &Pipeline::facesDetected, picker, [this, picker, slider, frame, chosen] {
    const persona::FrameFaces& faces = pipeline_->faces();
    picker->setFrame(faces);
    chosen->setText(tr("no face chosen"));
    if (faces.video.frameCount > 0) {
      slider->setRange(0, faces.video.frameCount - 1);
      frame->setRange(0, faces.video.frameCount - 1);
      slider->setEnabled(true);
    }
  });
  connect(picker, &FacePicker::picked, &d, [picker, whom, chosen](int face) {
    whom->setCurrentIndex(2);
    const auto& b = picker->choice()->box;
    chosen->setText(tr("following face %1 of frame %2, forward and backward from there "
                       "(persona track --face-at %2 --face box=%3,%4,%5,%6)")
                        .arg(face + 1)
                        .arg(picker->frame())
                        .arg(b.x)
                        .arg(b.y)
                        .arg(b.width)
                        .arg(b.height));
  });
  d.resize(760, 640);
  if (d.exec() != QDialog::Accepted) return;
  persona::TrackOptions o;
  if (whom->currentIndex() == 1) o.choice = persona::FaceChoice::Identity;
  if (whom->currentIndex() == 2) {
    if (!picker->choice()) {
      emit window_->session()->message(ReviewSession::Error,
                                       tr("Track: detect the faces and click one to follow"));
      return;
    }
    o = *picker->choice();
  }
  pipeline_->track(video->text(), out->text(), tracker(), o);
}

void PipelinePanel::neutralDialog() {
  auto* track = sourceBox(files(persona::SourceKind::Track), QStringLiteral("neutralTrack"));
  auto* model = sourceBox(files(persona::SourceKind::Model), QStringLiteral("neutralModel"));
  auto* rule = new QComboBox;
  rule->setEditable(true);
  rule->addItems({QStringLiteral("auto"), QStringLiteral("first-second")});
  rule->setToolTip(tr("auto, first-second, or a frame index"));
  QDialog d(this);
  if (!ask(d, tr("Estimate the neutral"),
           {{tr("Track"), track}, {tr("Model (reference)"), model}, {tr("Rule or frame"), rule}}))
    return;
  try {
    pipeline_->estimateNeutral(track->currentText(), model->currentText(), -1,
                               persona::NeutralChoice::parse(rule->currentText().toStdString()));
  } catch (const std::exception& e) {
    emit window_->session()->message(ReviewSession::Error, QString::fromUtf8(e.what()));
  }
}

void PipelinePanel::buildDialog() {
  auto* model = sourceBox(files(persona::SourceKind::Model), QStringLiteral("buildModel"));
  auto* track = sourceBox(files(persona::SourceKind::Track), QStringLiteral("buildTrack"));
  QLineEdit* out = outputBeside(track, QStringLiteral(".persona.json"));
  QSpinBox* face = faceBox();
  QComboBox* neutral = neutralBox();
  // The frame of the last neutral estimate, when there is one.
  for (const auto& f : pipeline_->neutrals())
    if (f.estimate && !f.estimate->info.frames.empty())
      neutral->addItem(
          QString::number(f.estimate->info.frames[f.estimate->info.frames.size() / 2]));
  auto* l3 = new QDoubleSpinBox;
  l3->setDecimals(3);
  l3->setRange(0.0, 1.0);
  l3->setSingleStep(0.01);
  l3->setValue(persona::BuildOptions{}.l3Fraction);
  QComboBox* registration = registrationBox();
  QComboBox* shape = shapeBox();
  QDialog d(this);
  if (!ask(d, tr("Build a Persona"),
           {{tr("Model"), model},
            {tr("Actor's track"), track},
            {tr("Face"), face},
            {tr("Neutral (rule or frame)"), neutral},
            {tr("Registration"), registration},
            {tr("Neutral depth"), shape},
            {tr("l3 (fraction)"), l3},
            {tr("Persona file"), out}}))
    return;
  try {
    persona::BuildOptions o;
    o.face = face->value();
    o.neutral = persona::NeutralChoice::parse(neutral->currentText().toStdString());
    o.registration = persona::registrationFromString(registration->currentText().toStdString());
    o.shape = persona::shapeSourceFromString(shape->currentText().toStdString());
    o.l3Fraction = l3->value();
    pipeline_->build(model->currentText(), track->currentText(), out->text(), o);
  } catch (const std::exception& e) {
    emit window_->session()->message(ReviewSession::Error, QString::fromUtf8(e.what()));
  }
}

void PipelinePanel::driveDialog() {
  auto* model = sourceBox(files(persona::SourceKind::Model), QStringLiteral("driveModel"));
  auto* persona = sourceBox(files(persona::SourceKind::Persona), QStringLiteral("drivePersona"));
  auto* track = sourceBox(files(persona::SourceKind::Track), QStringLiteral("driveTrack"));
  QLineEdit* out = outputBeside(track, QStringLiteral(".keyframes.json"));
  QSpinBox* face = faceBox();
  QComboBox* neutral = neutralBox();
  QComboBox* registration = registrationBox();
  QComboBox* shape = shapeBox();
  QDialog d(this);
  if (!ask(d, tr("Drive a Persona"),
           {{tr("Model"), model},
            {tr("Persona"), persona},
            {tr("User's track"), track},
            {tr("Face"), face},
            {tr("Neutral (rule or frame)"), neutral},
            {tr("Registration"), registration},
            {tr("Neutral depth"), shape},
            {tr("Keyframes file"), out}}))
    return;
  try {
    persona::DriveOptions o;
    o.face = face->value();
    o.neutral = persona::NeutralChoice::parse(neutral->currentText().toStdString());
    o.registration = persona::registrationFromString(registration->currentText().toStdString());
    o.shape = persona::shapeSourceFromString(shape->currentText().toStdString());
    pipeline_->drive(model->currentText(), persona->currentText(), track->currentText(),
                     out->text(), o);
  } catch (const std::exception& e) {
    emit window_->session()->message(ReviewSession::Error, QString::fromUtf8(e.what()));
  }
}

}  // namespace studio
