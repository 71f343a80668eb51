#include "training_mode.h"

#include <QBarCategoryAxis>
#include <QBarSeries>
#include <QBarSet>
#include <QChart>
#include <QChartView>
#include <QComboBox>
#include <QFileInfo>
#include <QFormLayout>
#include <QFutureWatcher>
#include <QGridLayout>
#include <QHBoxLayout>
#include <QHeaderView>
#include <QLabel>
#include <QLineSeries>
#include <QPromise>
#include <QScatterSeries>
#include <QSlider>
#include <QTableWidget>
#include <QThreadPool>
#include <QVBoxLayout>
#include <QValueAxis>
#include <algorithm>
#include <map>

#include "main_window.h"
#include "mode_tabs.h"
#include "review_session.h"

namespace studio {

namespace {
QString qs(const std::string& s) { return QString::fromStdString(s); }

QChartView* chartView(const QString& name, const QString& title) {
  auto* chart = new QChart;
  chart->setTitle(title);
  chart->setObjectName(name);
  chart->legend()->setAlignment(Qt::AlignBottom);
  auto* view = new QChartView(chart);
  view->setObjectName(name + QStringLiteral("View"));
  view->setRenderHint(QPainter::Antialiasing);
  view->setMinimumSize(200, 140);
  return view;
}

void clear(QChart* chart) {
  chart->removeAllSeries();
  for (QAbstractAxis* a : chart->axes()) {
    chart->removeAxis(a);
    delete a;
  }
}

QValueAxis* valueAxis(const QString& title, double lo, double hi) {
  auto* a = new QValueAxis;
  a->setTitleText(title);
  a->setRange(lo, hi);
  return a;
}

QColor classColour(int i, int n) {
  return QColor::fromHsv(n > 0 ? (i * 300 / std::max(1, n)) % 360 : 0, 200, 210);
}
}  // namespace

TrainingMode::TrainingMode(MainWindow* window)
    : QWidget(window),
      session_(window->session()),
      models_(new QComboBox),
      tracks_(new QComboBox),
      components_(new QComboBox),
      frame_(new QSlider(Qt::Horizontal)),
      frameLabel_(new QLabel),
      summary_(new QLabel),
      accuracy_(chartView(QStringLiteral("trainingAccuracyChart"),
                          tr("Held-out accuracy and acceptance level (%)"))),
      variance_(chartView(QStringLiteral("trainingVarianceChart"),
                          tr("PCA cumulative explained variance (%)"))),
      scatter_(chartView(QStringLiteral("trainingScatterChart"),
                         tr("Samples in the first two principal components"))),
      confusion_(new QTableWidget) {
  setObjectName(QStringLiteral("trainingPage"));
  models_->setObjectName(QStringLiteral("trainingModel"));
  tracks_->setObjectName(QStringLiteral("trainingTrack"));
  components_->setObjectName(QStringLiteral("trainingComponent"));
  frame_->setObjectName(QStringLiteral("trainingFrame"));
  confusion_->setObjectName(QStringLiteral("trainingConfusion"));
  confusion_->setEditTriggers(QAbstractItemView::NoEditTriggers);
  confusion_->setMinimumSize(200, 120);
  confusion_->horizontalHeader()->setDefaultSectionSize(34);
  confusion_->verticalHeader()->setDefaultSectionSize(20);
  summary_->setObjectName(QStringLiteral("trainingSummary"));
  summary_->setWordWrap(true);
  models_->setToolTip(
      tr("A model of the workspace (its report is MODEL.report/report.json or "
         "report/report.json beside it)"));
  tracks_->setToolTip(
      tr("A track of the workspace: its selected frame is drawn among the "
         "samples"));
  frame_->setToolTip(tr("The track's frame shown in the scatter"));
  frame_->setEnabled(false);

  auto* top = new QHBoxLayout;
  auto* form = new QFormLayout;
  form->addRow(tr("Model"), models_);
  form->addRow(tr("Component"), components_);
  auto* form2 = new QFormLayout;
  form2->addRow(tr("Track"), tracks_);
  auto* frameRow = new QHBoxLayout;
  frameRow->addWidget(frame_, 1);
  frameRow->addWidget(frameLabel_);
  form2->addRow(tr("Frame"), frameRow);
  top->addLayout(form, 1);
  top->addLayout(form2, 1);
  auto* grid = new QGridLayout;
  grid->addWidget(accuracy_, 0, 0);
  grid->addWidget(variance_, 0, 1);
  auto* confusionBox = new QVBoxLayout;
  auto* confusionTitle =
      new QLabel(tr("Confusion matrix (rows: truth, columns: predicted; "
                    "held-out scans)"));
  confusionBox->addWidget(confusionTitle);
  confusionBox->addWidget(confusion_);
  grid->addLayout(confusionBox, 1, 0);
  grid->addWidget(scatter_, 1, 1);
  auto* layout = new QVBoxLayout(this);
  layout->addLayout(top);
  layout->addWidget(summary_);
  layout->addLayout(grid, 1);

  connect(models_, &QComboBox::activated, this,
          [this](int i) { showModel(models_->itemData(i).toString()); });
  connect(tracks_, &QComboBox::activated, this,
          [this](int i) { showTrack(tracks_->itemData(i).toString()); });
  connect(components_, &QComboBox::activated, this, &TrainingMode::selectComponent);
  connect(frame_, &QSlider::valueChanged, this, &TrainingMode::selectFrame);
  connect(session_, &ReviewSession::workspaceChanged, this, &TrainingMode::refreshSources);
  connect(session_, &ReviewSession::message, this, [this](int, const QString& text) {
    if (text.startsWith(QStringLiteral("added "))) refreshSources();
  });
  window->modes()->addMode(this, tr("Training"), QStringLiteral("trainingMode"));
  refreshSources();
}

QChart* TrainingMode::accuracyChart() const { return accuracy_->chart(); }
QChart* TrainingMode::varianceChart() const { return variance_->chart(); }
QChart* TrainingMode::scatterChart() const { return scatter_->chart(); }

QString TrainingMode::workFolder() const {
  if (const auto* ws = session_->workspace()) {
    const auto folders = ws->sources(persona::SourceKind::WorkFolder);
    if (!folders.empty()) return qs(folders.front().string());
  }
  return {};
}

void TrainingMode::refreshSources() {
  auto fill = [](QComboBox* box, const std::vector<std::filesystem::path>& files) {
    const QString current = box->currentData().toString();
    box->clear();
    for (const auto& f : files) box->addItem(QFileInfo(qs(f.string())).fileName(), qs(f.string()));
    const int i = box->findData(current);
    if (i >= 0) box->setCurrentIndex(i);
  };
  const auto* ws = session_->workspace();
  fill(models_,
       ws ? ws->sources(persona::SourceKind::Model) : std::vector<std::filesystem::path>{});
  fill(tracks_,
       ws ? ws->sources(persona::SourceKind::Track) : std::vector<std::filesystem::path>{});
  // The model shown (or loading) again when it is still a source and the work folder is the
  // same, else the first model of the workspace (another workspace, another work folder).
  if (models_->count() == 0) return;
  const bool pending = loading();
  const QString model = pending ? loading_.model : data_->modelFile();
  const QString work = pending ? loading_.work : shownWork_;
  const bool listed = !model.isEmpty() && models_->findData(model) >= 0;
  if (!listed || work != workFolder()) showModel(listed ? model : models_->itemData(0).toString());
}

bool TrainingMode::showModel(const QString& modelFile) {
  if (modelFile.isEmpty()) return false;
  const QString work = workFolder();
  const int generation = ++generation_;
  loading_ = {modelFile, work};
  summary_->setText(tr("Loading %1…").arg(QFileInfo(modelFile).fileName()));
  components_->setEnabled(false);
  // The model, its report and the work folder's results are read on a pool thread; only the
  // latest request is shown (a switch of model or work folder while one loads drops it).
  struct Loaded {
    QString report;
    std::shared_ptr<TrainingData> data;
    QString error;
  };
  auto promise = std::make_shared<QPromise<Loaded>>();
  auto* watcher = new QFutureWatcher<Loaded>(this);
  connect(watcher, &QFutureWatcherBase::finished, this, [this, watcher, generation, modelFile] {
    watcher->deleteLater();
    if (generation != generation_) {
      emit loadDropped(modelFile);
      return;
    }
    const Loaded r = watcher->future().result();
    const QString work = loading_.work;
    loading_ = {};
    components_->setEnabled(true);
    if (!r.data) {
      summary_->setText(tr("%1 could not be read").arg(QFileInfo(modelFile).fileName()));
      emit session_->message(ReviewSession::Error, tr("Training view: %1").arg(r.error));
      emit modelShown(modelFile, false);
      return;
    }
    data_ = r.data;
    shownWork_ = work;
    shown(modelFile, r.report);
    emit modelShown(modelFile, true);
  });
  watcher->setFuture(promise->future());
  promise->start();
  QThreadPool::globalInstance()->start([promise, modelFile, work] {
    Loaded r;
    try {
      r.report = findReport(modelFile);
      auto data = std::make_shared<TrainingData>();
      data->load(modelFile, r.report, work);
      r.data = std::move(data);
    } catch (const std::exception& e) {
      r.error = QString::fromUtf8(e.what());
    }
    promise->addResult(std::move(r));
    promise->finish();
  });
  return true;
}

void TrainingMode::shown(const QString& modelFile, const QString& report) {
  if (models_->findData(modelFile) < 0)
    models_->addItem(QFileInfo(modelFile).fileName(), modelFile);
  models_->setCurrentIndex(models_->findData(modelFile));
  if (report.isEmpty())
    emit session_->message(ReviewSession::Warning,
                           tr("Training view: %1 has no report (train with a report to see its "
                              "held-out figures)")
                               .arg(modelFile));
  components_->clear();
  for (const auto& c : data_->model().components) components_->addItem(qs(c.component));
  // Accuracy of every component against its acceptance level, as the report has them.
  QChart* chart = accuracy_->chart();
  clear(chart);
  auto* held = new QBarSet(tr("held-out accuracy"));
  auto* level = new QBarSet(tr("acceptance level"));
  QStringList names;
  for (std::size_t k = 0; k < data_->model().components.size(); ++k) {
    const auto* e = data_->evaluation(k);
    names << qs(data_->model().components[k].component);
    *held << (e && e->evaluated() ? 100.0 * e->accuracy : 0.0);
    *level << 100.0 * persona::acceptanceLevel(data_->model().components[k].component);
  }
  auto* bars = new QBarSeries;
  bars->setName(tr("accuracy"));
  bars->append(held);
  bars->append(level);
  chart->addSeries(bars);
  auto* categories = new QBarCategoryAxis;
  categories->append(names);
  chart->addAxis(categories, Qt::AlignBottom);
  bars->attachAxis(categories);
  auto* y = valueAxis(tr("%"), 0, 100);
  chart->addAxis(y, Qt::AlignLeft);
  bars->attachAxis(y);
  summary_->setText(
      tr("%1: %2 scans, %3 held-out subjects (%4); report %5")
          .arg(QFileInfo(modelFile).fileName())
          .arg(data_->report().scans)
          .arg(data_->report().testSubjects.size())
          .arg(qs(data_->model().provenance.classifier),
               report.isEmpty() ? tr("missing") : QFileInfo(report).absoluteFilePath()));
  selectComponent(0);
  if (!trackFile_.isEmpty()) showTrack(trackFile_);
}

void TrainingMode::selectComponent(int k) {
  if (!data_->loaded() || k < 0 || k >= static_cast<int>(data_->model().components.size())) return;
  components_->setCurrentIndex(k);
  refreshComponent();
  if (!trackFile_.isEmpty()) showTrack(trackFile_);
}

void TrainingMode::refreshComponent() {
  const std::size_t k = static_cast<std::size_t>(components_->currentIndex());
  const persona::ComponentModel& cm = data_->model().components[k];
  const persona::ComponentEvaluation* e = data_->evaluation(k);
  // The PCA's cumulative explained variance (the report's figures), and the dimension kept.
  QChart* chart = variance_->chart();
  clear(chart);
  auto* curve = new QLineSeries;
  curve->setName(tr("cumulative variance"));
  auto* kept = new QScatterSeries;
  kept->setName(tr("kept (%1 axes)").arg(cm.pca.dimensions()));
  kept->setMarkerSize(10);
  const std::vector<double> cumulative = e ? e->cumulativeVariance : cm.pca.cumulativeRatio();
  for (std::size_t i = 0; i < cumulative.size(); ++i)
    curve->append(static_cast<double>(i + 1), 100.0 * cumulative[i]);
  const int dims = e ? e->pcaDimensions : cm.pca.dimensions();
  if (dims >= 1 && dims <= static_cast<int>(cumulative.size()))
    kept->append(dims, 100.0 * cumulative[dims - 1]);
  chart->addSeries(curve);
  chart->addSeries(kept);
  auto* x = valueAxis(tr("principal axes"), 1, std::max<double>(2, cumulative.size()));
  x->setLabelFormat(QStringLiteral("%d"));
  auto* y = valueAxis(tr("%"), cumulative.empty() ? 0 : 100.0 * cumulative.front() - 5, 100);
  chart->addAxis(x, Qt::AlignBottom);
  chart->addAxis(y, Qt::AlignLeft);
  for (auto* s : {static_cast<QAbstractSeries*>(curve), static_cast<QAbstractSeries*>(kept)}) {
    s->attachAxis(x);
    s->attachAxis(y);
  }
  // The confusion matrix of the held-out scans, cells shaded by their share of the row.
  confusion_->clear();
  const std::vector<std::string>& classes = e ? e->classes : cm.classes;
  confusion_->setRowCount(static_cast<int>(classes.size()));
  confusion_->setColumnCount(static_cast<int>(classes.size()));
  QStringList labels;
  for (const auto& c : classes) labels << qs(c);
  confusion_->setHorizontalHeaderLabels(labels);
  confusion_->setVerticalHeaderLabels(labels);
  if (e)
    for (std::size_t t = 0; t < e->confusion.size(); ++t) {
      int row = 0;
      for (int n : e->confusion[t]) row += n;
      for (std::size_t p = 0; p < e->confusion[t].size(); ++p) {
        const int n = e->confusion[t][p];
        auto* item = new QTableWidgetItem(n ? QString::number(n) : QString());
        item->setTextAlignment(Qt::AlignCenter);
        const double share = row ? static_cast<double>(n) / row : 0.0;
        item->setBackground(t == p ? QColor::fromHsvF(0.33, share * 0.7, 1.0)
                                   : QColor::fromHsvF(0.0, share * 0.8, 1.0));
        item->setToolTip(tr("truth %1, predicted %2: %3 of %4")
                             .arg(labels[static_cast<int>(t)], labels[static_cast<int>(p)])
                             .arg(n)
                             .arg(row));
        confusion_->setItem(static_cast<int>(t), static_cast<int>(p), item);
      }
    }
  // The database in the first two principal components, one series per class.
  chart = scatter_->chart();
  clear(chart);
  frameSeries_ = nullptr;
  std::map<std::string, QScatterSeries*> byClass;
  for (std::size_t i = 0; i < cm.classes.size(); ++i) {
    auto* s = new QScatterSeries;
    s->setName(qs(cm.classes[i]));
    s->setMarkerSize(7);
    s->setColor(classColour(static_cast<int>(i), static_cast<int>(cm.classes.size())));
    s->setBorderColor(Qt::transparent);
    byClass[cm.classes[i]] = s;
  }
  double lo1 = -1, hi1 = 1, lo2 = -1, hi2 = 1;
  for (const auto& p : data_->samples(k)) {
    byClass.at(p.label)->append(p.pc1, p.pc2);
    lo1 = std::min(lo1, p.pc1);
    hi1 = std::max(hi1, p.pc1);
    lo2 = std::min(lo2, p.pc2);
    hi2 = std::max(hi2, p.pc2);
  }
  for (const auto& c : cm.classes) chart->addSeries(byClass[c]);
  frameSeries_ = new QScatterSeries;
  frameSeries_->setName(tr("selected frame"));
  frameSeries_->setMarkerShape(QScatterSeries::MarkerShapeRectangle);
  frameSeries_->setMarkerSize(14);
  frameSeries_->setColor(Qt::black);
  frameSeries_->setBorderColor(Qt::white);
  chart->addSeries(frameSeries_);
  const double m1 = 0.08 * (hi1 - lo1), m2 = 0.08 * (hi2 - lo2);
  auto* pc1 = valueAxis(tr("PC 1"), lo1 - m1, hi1 + m1);
  auto* pc2 = valueAxis(tr("PC 2"), lo2 - m2, hi2 + m2);
  chart->addAxis(pc1, Qt::AlignBottom);
  chart->addAxis(pc2, Qt::AlignLeft);
  for (QAbstractSeries* s : chart->series()) {
    s->attachAxis(pc1);
    s->attachAxis(pc2);
  }
  chart->legend()->setVisible(cm.classes.size() <= 12);
  scatter_->chart()->setTitle(
      data_->hasSamples()
          ? tr("%1: samples in the first two principal components").arg(qs(cm.component))
          : tr("%1: no work folder in the workspace, no samples").arg(qs(cm.component)));
}

bool TrainingMode::showTrack(const QString& trackFile) {
  if (!data_->loaded()) return false;
  try {
    frames_ = data_->trackFrames(static_cast<std::size_t>(components_->currentIndex()), trackFile);
  } catch (const std::exception& e) {
    emit session_->message(ReviewSession::Error,
                           tr("Training view: %1").arg(QString::fromUtf8(e.what())));
    frames_.clear();
    trackFile_.clear();
    frame_->setEnabled(false);
    return false;
  }
  trackFile_ = trackFile;
  if (tracks_->findData(trackFile) < 0)
    tracks_->addItem(QFileInfo(trackFile).fileName(), trackFile);
  tracks_->setCurrentIndex(tracks_->findData(trackFile));
  const int keep = std::clamp(frame_->value(), 0, std::max(0, int(frames_.size()) - 1));
  frame_->blockSignals(true);
  frame_->setRange(0, std::max(0, static_cast<int>(frames_.size()) - 1));
  frame_->setValue(keep);
  frame_->blockSignals(false);
  frame_->setEnabled(!frames_.empty());
  refreshFrame();
  return true;
}

void TrainingMode::selectFrame(int position) {
  if (frame_->value() != position)
    frame_->setValue(position);  // emits again
  else
    refreshFrame();
}

void TrainingMode::refreshFrame() {
  if (!frameSeries_) return;
  frameSeries_->clear();
  const int i = frame_->value();
  if (i < 0 || i >= static_cast<int>(frames_.size())) {
    frameLabel_->clear();
    return;
  }
  const auto& f = frames_[static_cast<std::size_t>(i)];
  if (f.pcs) frameSeries_->append((*f.pcs)(0), (*f.pcs)(1));
  frameLabel_->setText(f.pcs ? tr("frame %1").arg(f.index)
                             : tr("frame %1 (not tracked)").arg(f.index));
}

}  // namespace studio
