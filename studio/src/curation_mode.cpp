#include "curation_mode.h"

#include <QAction>
#include <QComboBox>
#include <QDockWidget>
#include <QDoubleSpinBox>
#include <QEvent>
#include <QFormLayout>
#include <QGroupBox>
#include <QHBoxLayout>
#include <QHeaderView>
#include <QLabel>
#include <QLineEdit>
#include <QListWidget>
#include <QPainter>
#include <QPushButton>
#include <QScrollArea>
#include <QSplitter>
#include <QTreeWidget>
#include <QVBoxLayout>
#include <algorithm>
#include <cstdio>
#include <functional>

#include "actor_frames.h"
#include "curation_session.h"
#include "main_window.h"
#include "mask_view.h"
#include "mode_tabs.h"
#include "persona/learn/components.h"
#include "persona/mask/mask_topology.h"
#include "persona/workspace/workspace.h"
#include "review_session.h"
#include "show_watcher.h"

namespace studio {

namespace {
constexpr int kComponentRole = Qt::UserRole + 1;
constexpr int kLabelRole = Qt::UserRole + 2;
constexpr int kMaskRole = Qt::UserRole + 3;
constexpr int kFrameRole = Qt::UserRole + 4;

QPushButton* button(const QString& text, const QString& name, const QString& tip) {
  auto* b = new QPushButton(text);
  b->setObjectName(name);
  b->setToolTip(tip);
  return b;
}

QString fmt(const char* f, double v) {
  char b[64];
  std::snprintf(b, sizeof b, f, v);
  return QString::fromLatin1(b);
}

}  // namespace

CurationMode::CurationMode(MainWindow* window)
    : QObject(window),
      window_(window),
      session_(new CurationSession(this)),
      frames_(new ActorFrames(this)) {
  setObjectName(QStringLiteral("curationMode"));
  // The page: the class's masks as thumbnails | the selected mask's frame above its 3D view.
  page_ = new QWidget;
  page_->setObjectName(QStringLiteral("curationPage"));
  auto* split = new QSplitter(Qt::Horizontal, page_);
  masks_ = new QListWidget;
  masks_->setObjectName(QStringLiteral("curationMasks"));
  masks_->setViewMode(QListView::IconMode);
  masks_->setIconSize(QSize(160, 160));
  masks_->setResizeMode(QListView::Adjust);
  masks_->setMovement(QListView::Static);
  masks_->setSpacing(6);
  masks_->setSelectionMode(QAbstractItemView::ExtendedSelection);
  masks_->setToolTip(
      tr("The class's masks, each on its source frame (Ctrl/Shift+click selects "
         "several for a split)"));
  auto* right = new QSplitter(Qt::Vertical);
  source_ = new QLabel(tr("no mask selected"));
  source_->setObjectName(QStringLiteral("curationSourceFrame"));
  source_->setAlignment(Qt::AlignCenter);
  source_->setMinimumSize(240, 180);
  source_->setSizePolicy(QSizePolicy::Ignored, QSizePolicy::Ignored);
  maskView_ = new MaskView;
  right->addWidget(source_);
  right->addWidget(maskView_);
  right->setStretchFactor(0, 3);
  right->setStretchFactor(1, 2);
  split->addWidget(masks_);
  split->addWidget(right);
  split->setStretchFactor(0, 2);
  split->setStretchFactor(1, 3);
  status_ = new QLabel;
  status_->setObjectName(QStringLiteral("curationStatus"));
  auto* pageLayout = new QVBoxLayout(page_);
  pageLayout->setContentsMargins(2, 2, 2, 2);
  pageLayout->addWidget(split, 1);
  pageLayout->addWidget(status_);

  // Left dock: the Persona and its classes.
  auto* left = new QWidget;
  auto* leftLayout = new QVBoxLayout(left);
  personaBox_ = new QComboBox;
  personaBox_->setObjectName(QStringLiteral("curationPersona"));
  personaBox_->setToolTip(tr("The workspace's Persona files (File ▸ Add to workspace adds one)"));
  classes_ = new QTreeWidget;
  classes_->setObjectName(QStringLiteral("curationClasses"));
  classes_->setColumnCount(4);
  classes_->setHeaderLabels({tr("Class"), tr("Kind"), tr("Masks"), tr("Pruned")});
  classes_->header()->setSectionResizeMode(0, QHeaderView::Stretch);
  classes_->setRootIsDecorated(true);
  leftLayout->addWidget(personaBox_);
  leftLayout->addWidget(classes_, 1);
  classesDock_ = new QDockWidget(tr("Persona classes"), window);
  classesDock_->setObjectName(QStringLiteral("curationClassesDock"));
  classesDock_->setWidget(left);
  window->addDockWidget(Qt::LeftDockWidgetArea, classesDock_);

  // Right dock: the edits.
  auto* edits = new QWidget;
  auto* e = new QVBoxLayout(edits);
  auto* maskBox = new QGroupBox(tr("Mask"));
  auto* mb = new QVBoxLayout(maskBox);
  delete_ = button(tr("Delete mask"), QStringLiteral("curationDelete"),
                   tr("Delete the selected mask from its class (Del)"));
  prefer_ = button(tr("Mark preferred"), QStringLiteral("curationPrefer"),
                   tr("Make the selected mask the class's preferred one (driving takes it when it "
                      "ties with the nearest mask)"));
  mb->addWidget(delete_);
  mb->addWidget(prefer_);
  auto* classBox = new QGroupBox(tr("Class"));
  auto* cf = new QFormLayout(classBox);
  targetBox_ = new QComboBox;
  targetBox_->setObjectName(QStringLiteral("curationTarget"));
  targetBox_->setToolTip(tr("Another class of the same component"));
  move_ = button(tr("Move mask to class"), QStringLiteral("curationMove"),
                 tr("Move the selected mask to the class chosen above"));
  merge_ = button(tr("Merge class into it"), QStringLiteral("curationMerge"),
                  tr("Move every mask of the selected class to the class chosen above"));
  newLabel_ = new QLineEdit;
  newLabel_->setObjectName(QStringLiteral("curationNewLabel"));
  newLabel_->setPlaceholderText(tr("new class label"));
  split_ = button(tr("Split selected masks off"), QStringLiteral("curationSplit"),
                  tr("Move the selected masks to a new class of the label typed"));
  cf->addRow(tr("Class"), targetBox_);
  cf->addRow(move_);
  cf->addRow(merge_);
  cf->addRow(tr("New"), newLabel_);
  cf->addRow(split_);
  auto* pruneBox = new QGroupBox(tr("Prune again"));
  auto* pf = new QFormLayout(pruneBox);
  l3_ = new QDoubleSpinBox;
  l3_->setObjectName(QStringLiteral("curationL3"));
  l3_->setDecimals(3);
  l3_->setRange(0.001, 1.0);
  l3_->setSingleStep(0.01);
  l3_->setValue(0.05);
  l3_->setToolTip(tr("l3 as a fraction of the mouth-/eye-corner distance"));
  preview_ = button(tr("Preview"), QStringLiteral("curationPrunePreview"),
                    tr("List what pruning with this l3 would remove; nothing changes"));
  applyPrune_ = button(tr("Apply pruning"), QStringLiteral("curationPruneApply"),
                       tr("Prune with this l3 (drops the masks listed; undoable)"));
  pruneList_ = new QListWidget;
  pruneList_->setObjectName(QStringLiteral("curationPruneList"));
  pruneList_->setMaximumHeight(120);
  auto* pb = new QHBoxLayout;
  pb->addWidget(preview_);
  pb->addWidget(applyPrune_);
  pf->addRow(tr("l3"), l3_);
  pf->addRow(pb);
  pf->addRow(pruneList_);
  auto* fileBox = new QGroupBox(tr("Persona file"));
  auto* fb = new QHBoxLayout(fileBox);
  undo_ = button(tr("Undo"), QStringLiteral("curationUndo"),
                 tr("Undo the Persona's last edit (Ctrl+Z)"));
  redo_ = button(tr("Redo"), QStringLiteral("curationRedo"), tr("Redo (Ctrl+Shift+Z)"));
  save_ = button(tr("Save"), QStringLiteral("curationSave"),
                 tr("Write the curated Persona over its file, atomically (Ctrl+S)"));
  fb->addWidget(undo_);
  fb->addWidget(redo_);
  fb->addWidget(save_);
  history_ = new QListWidget;
  history_->setObjectName(QStringLiteral("curationHistory"));
  history_->setToolTip(
      tr("The Persona's curation edits, oldest first (who, when; undone ones "
         "greyed)"));
  e->addWidget(maskBox);
  e->addWidget(classBox);
  e->addWidget(pruneBox);
  e->addWidget(fileBox);
  e->addWidget(new QLabel(tr("Edits")));
  e->addWidget(history_, 1);
  auto* scroll = new QScrollArea;
  scroll->setWidget(edits);
  scroll->setWidgetResizable(true);
  scroll->setFrameShape(QFrame::NoFrame);
  editDock_ = new QDockWidget(tr("Curation"), window);
  editDock_->setObjectName(QStringLiteral("curationEditDock"));
  editDock_->setWidget(scroll);
  window->addDockWidget(Qt::RightDockWidgetArea, editDock_);

  window->modes()->addMode(page_, tr("Persona"), QStringLiteral("personaMode"),
                           {classesDock_, editDock_});

  // Keys of the mode, declared to ModeTabs: active only while the mode is shown, so Ctrl+Z
  // here undoes curation edits and in Review scans the scan's edits.
  QList<QAction*> keys;
  auto key = [&](const QKeySequence& k, const QString& name, void (CurationMode::*slot)()) {
    auto* a = new QAction(page_);
    a->setObjectName(name);
    a->setShortcut(k);
    a->setShortcutContext(Qt::WindowShortcut);
    connect(a, &QAction::triggered, this, slot);
    page_->addAction(a);
    keys << a;
  };
  key(QKeySequence::Undo, QStringLiteral("curationUndoAction"), &CurationMode::undo);
  key(QKeySequence(Qt::CTRL | Qt::SHIFT | Qt::Key_Z), QStringLiteral("curationRedoAction"),
      &CurationMode::redo);
  key(QKeySequence::Save, QStringLiteral("curationSaveAction"), &CurationMode::save);
  key(QKeySequence::Delete, QStringLiteral("curationDeleteAction"),
      &CurationMode::deleteSelectedMask);
  window->modes()->addModeActions(QStringLiteral("personaMode"), keys);
  page_->installEventFilter(new ShowWatcher(this, [this](bool shown) {
    // A Persona added to the workspace (File ▸ Add to workspace) since: list it, open one.
    if (shown && session_->hasWorkspace() &&
        session_->personaFiles().size() != personaBox_->count()) {
      if (session_->personaFile().isEmpty() && !session_->personaFiles().isEmpty())
        session_->openPersona(session_->personaFiles().front());
      else
        personaChanged();
    }
  }));

  connect(delete_, &QPushButton::clicked, this, &CurationMode::deleteSelectedMask);
  connect(prefer_, &QPushButton::clicked, this, &CurationMode::markSelectedPreferred);
  connect(move_, &QPushButton::clicked, this, &CurationMode::moveSelectedMask);
  connect(merge_, &QPushButton::clicked, this, &CurationMode::mergeSelectedClass);
  connect(split_, &QPushButton::clicked, this, &CurationMode::splitSelectedMasks);
  connect(preview_, &QPushButton::clicked, this, &CurationMode::previewPruning);
  connect(applyPrune_, &QPushButton::clicked, this, &CurationMode::applyPruning);
  connect(undo_, &QPushButton::clicked, this, &CurationMode::undo);
  connect(redo_, &QPushButton::clicked, this, &CurationMode::redo);
  connect(save_, &QPushButton::clicked, this, &CurationMode::save);
  connect(l3_, &QDoubleSpinBox::valueChanged, pruneList_, &QListWidget::clear);
  connect(newLabel_, &QLineEdit::textChanged, this, &CurationMode::updateActions);

  connect(classes_, &QTreeWidget::currentItemChanged, this, [this](QTreeWidgetItem* item) {
    if (rebuilding_ || !item) return;
    component_ = item->data(0, kComponentRole).toString();
    label_ = item->data(0, kLabelRole).toString();
    rebuildMasks();
  });
  connect(masks_, &QListWidget::itemSelectionChanged, this, [this] {
    if (rebuilding_) return;
    showMask();
    updateActions();
  });
  connect(personaBox_, &QComboBox::currentTextChanged, this, [this](const QString& file) {
    if (!rebuilding_ && file != session_->personaFile()) session_->openPersona(file);
  });

  connect(session_, &CurationSession::personaChanged, this, &CurationMode::personaChanged);
  connect(session_, &CurationSession::message, window->session(), &ReviewSession::message);
  connect(frames_, &ActorFrames::frameReady, this, &CurationMode::updateThumbnail);
  connect(frames_, &ActorFrames::failed, this, [this](const QString& m) {
    emit window_->session()->message(ReviewSession::Warning, tr("actor video: %1").arg(m));
  });
  connect(window->session(), &ReviewSession::workspaceChanged, this,
          &CurationMode::workspaceChanged);
  workspaceChanged();
}

CurationMode::~CurationMode() = default;

void CurationMode::workspaceChanged() {
  const persona::Workspace* ws = window_->session()->workspace();
  frames_->clear();
  session_->setWorkspace(ws ? QString::fromStdString(ws->file().string()) : QString());
  const QStringList files = session_->personaFiles();
  if (!files.isEmpty()) session_->openPersona(files.front());
}

void CurationMode::personaChanged() {
  rebuilding_ = true;
  personaBox_->clear();
  personaBox_->addItems(session_->personaFiles());
  personaBox_->setCurrentText(session_->personaFile());
  rebuilding_ = false;
  const persona::Persona* p = session_->persona();
  if (p) {
    l3_->blockSignals(true);
    l3_->setValue(p->prune.l3Fraction);
    l3_->blockSignals(false);
    QSet<int> frames;
    for (const auto& c : p->components)
      for (const auto& k : c.classes)
        for (const auto& m : k.masks) frames.insert(m.source.frame);
    frames_->request(session_->actorVideo(), frames);
  }
  pruneList_->clear();
  rebuildClasses();
  history_->clear();
  for (const auto& r : session_->history()) {
    auto* item = new QListWidgetItem(QStringLiteral("%1 · %2 · %3")
                                         .arg(QString::fromStdString(r.description),
                                              QString::fromStdString(r.author),
                                              QString::fromStdString(r.at)));
    if (r.state != persona::EditState::Active) {
      item->setForeground(Qt::gray);
      item->setText(item->text() + QStringLiteral(" (%1)").arg(
                                       QString::fromUtf8(std::string(toString(r.state)).c_str())));
    }
    history_->addItem(item);
  }
  const QString name = QString::fromStdString(
      std::filesystem::path(session_->personaFile().toStdString()).filename().string());
  status_->setText(!p ? tr("No Persona: add one to the workspace (File ▸ Add to workspace)")
                      : tr("%1 · %2 masks%3")
                            .arg(name)
                            .arg(p->maskCount())
                            .arg(session_->unsaved() ? tr(" · unsaved edits") : QString()));
}

void CurationMode::rebuildClasses() {
  rebuilding_ = true;
  classes_->clear();
  QTreeWidgetItem* current = nullptr;
  QTreeWidgetItem* group = nullptr;
  QString groupName;
  for (const auto& r : session_->classRows()) {
    if (!group || groupName != r.component) {
      group = new QTreeWidgetItem(classes_, {r.component});
      group->setFlags(Qt::ItemIsEnabled);
      group->setExpanded(true);
      groupName = r.component;
    }
    auto* item = new QTreeWidgetItem(group, {r.label, r.composite ? tr("composite") : tr("simple"),
                                             QString::number(r.masks), QString::number(r.pruned)});
    item->setData(0, kComponentRole, r.component);
    item->setData(0, kLabelRole, r.label);
    item->setToolTip(
        0, tr("%1 frames classified %2; %3 masks, %4 removed by pruning%5")
               .arg(r.frames)
               .arg(r.label)
               .arg(r.masks)
               .arg(r.pruned)
               .arg(r.preferred >= 0 ? tr("; preferred mask %1").arg(r.preferred) : QString()));
    if (r.component == component_ && r.label == label_) current = item;
  }
  classes_->expandAll();
  if (!current) {
    component_.clear();
    label_.clear();
  }
  if (current) classes_->setCurrentItem(current);
  rebuilding_ = false;
  rebuildMasks();
}

bool CurationMode::selectClass(const QString& component, const QString& label) {
  for (int g = 0; g < classes_->topLevelItemCount(); ++g) {
    QTreeWidgetItem* group = classes_->topLevelItem(g);
    for (int i = 0; i < group->childCount(); ++i) {
      QTreeWidgetItem* item = group->child(i);
      if (item->data(0, kComponentRole).toString() == component &&
          item->data(0, kLabelRole).toString() == label) {
        classes_->setCurrentItem(item);
        return true;
      }
    }
  }
  return false;
}

bool CurationMode::selectMask(int index) {
  if (index < 0 || index >= masks_->count()) return false;
  masks_->clearSelection();
  masks_->setCurrentRow(index);
  masks_->item(index)->setSelected(true);
  return true;
}

int CurationMode::selectedMask() const {
  const auto sel = selectedMasks();
  return sel.size() == 1 ? sel.front() : -1;
}

std::vector<int> CurationMode::selectedMasks() const {
  std::vector<int> out;
  for (auto* item : masks_->selectedItems()) out.push_back(item->data(kMaskRole).toInt());
  std::sort(out.begin(), out.end());
  return out;
}

void CurationMode::rebuildMasks() {
  const int keep = masks_->currentRow();
  rebuilding_ = true;
  masks_->clear();
  targetBox_->clear();
  const persona::PersonaClass* k = session_->findClass(component_, label_);
  if (k) {
    for (std::size_t i = 0; i < k->masks.size(); ++i) {
      const auto& m = k->masks[i];
      auto* item = new QListWidgetItem(
          tr("frame %1 · φ %2%3")
              .arg(m.source.frame)
              .arg(fmt("%.2f", m.score))
              .arg(static_cast<int>(i) == k->preferred ? QStringLiteral(" ★") : QString()));
      item->setData(kMaskRole, static_cast<int>(i));
      item->setData(kFrameRole, m.source.frame);
      const QImage thumb = frames_->thumbnail(m.source.frame);
      if (!thumb.isNull())
        item->setIcon(QPixmap::fromImage(drawMask(thumb, static_cast<int>(i), false)));
      item->setSizeHint(QSize(176, 200));
      masks_->addItem(item);
    }
    const persona::PersonaComponent* c = session_->persona()->find(component_.toStdString());
    for (const auto& other : c->classes)
      if (other.label != k->label) targetBox_->addItem(QString::fromStdString(other.label));
  }
  rebuilding_ = false;
  if (k && !k->masks.empty())
    selectMask(std::clamp(keep, 0, static_cast<int>(k->masks.size()) - 1));
  showMask();
  updateActions();
}

void CurationMode::updateThumbnail(int frame) {
  const persona::PersonaClass* k = session_->findClass(component_, label_);
  if (!k) return;
  for (int i = 0; i < masks_->count(); ++i) {
    QListWidgetItem* item = masks_->item(i);
    if (item->data(kFrameRole).toInt() != frame) continue;
    item->setIcon(QPixmap::fromImage(drawMask(frames_->thumbnail(frame), i, false)));
    if (i == selectedMask()) showMask();
  }
}

QImage CurationMode::drawMask(const QImage& image, int maskIndex, bool large) const {
  const persona::PersonaClass* k = session_->findClass(component_, label_);
  if (!k || image.isNull() || maskIndex < 0 || maskIndex >= static_cast<int>(k->masks.size()))
    return image;
  const auto& mask = k->masks[static_cast<std::size_t>(maskIndex)];
  const auto pts = session_->maskInImage(mask);
  const QSize video = frames_->videoSize();
  if (!pts || video.isEmpty()) return image;
  QImage out = image.convertToFormat(QImage::Format_RGB32);
  QPainter painter(&out);
  painter.setRenderHint(QPainter::Antialiasing);
  const double sx = static_cast<double>(out.width()) / video.width();
  const double sy = static_cast<double>(out.height()) / video.height();
  auto at = [&](int v) {
    return QPointF((*pts)[static_cast<std::size_t>(v)].x() * sx,
                   (*pts)[static_cast<std::size_t>(v)].y() * sy);
  };
  painter.setPen(QPen(QColor(255, 160, 40, 200), large ? 1.4 : 0.8));
  const int n = static_cast<int>(pts->size());
  for (const auto& t : persona::MaskTopology::standard().triangles()) {
    if (t[0] >= n || t[1] >= n || t[2] >= n) continue;
    const QPointF poly[3] = {at(t[0]), at(t[1]), at(t[2])};
    painter.drawPolygon(poly, 3);
  }
  // The component's own vertices stand out.
  painter.setPen(Qt::NoPen);
  painter.setBrush(QColor(255, 230, 80));
  const double r = large ? 3.0 : 1.6;
  for (int v : persona::componentVertices(*persona::findComponent(component_.toStdString())))
    if (v < n) painter.drawEllipse(at(v), r, r);
  return out;
}

void CurationMode::showMask() {
  const persona::PersonaClass* k = session_->findClass(component_, label_);
  const int i = selectedMask();
  if (!k || i < 0 || i >= static_cast<int>(k->masks.size())) {
    maskView_->setMask({}, {});
    source_->setPixmap({});
    source_->setText(k ? tr("select a mask") : tr("select a class"));
    return;
  }
  const auto& m = k->masks[static_cast<std::size_t>(i)];
  maskView_->setMask(m.vertices,
                     persona::componentVertices(*persona::findComponent(component_.toStdString())));
  const QImage big = frames_->large(m.source.frame);
  if (big.isNull()) {
    source_->setPixmap({});
    source_->setText(session_->actorVideo().empty()
                         ? tr("frame %1 (the actor's video was not found)").arg(m.source.frame)
                         : tr("frame %1: decoding…").arg(m.source.frame));
  } else {
    const QImage drawn = drawMask(big, i, true);
    source_->setPixmap(QPixmap::fromImage(drawn).scaled(source_->size(), Qt::KeepAspectRatio,
                                                        Qt::SmoothTransformation));
  }
  source_->setToolTip(tr("%1 %2 mask %3: frame %4 at %5 s, φ %6%7")
                          .arg(component_, label_)
                          .arg(i)
                          .arg(m.source.frame)
                          .arg(fmt("%.2f", m.source.time), fmt("%.3f", m.score))
                          .arg(m.depthScan.empty()
                                   ? QString()
                                   : tr(", depth of %1").arg(QString::fromStdString(m.depthScan))));
}

void CurationMode::updateActions() {
  const bool persona = session_->persona() != nullptr;
  const bool cls = session_->findClass(component_, label_) != nullptr;
  const bool one = selectedMask() >= 0;
  const bool target = targetBox_->count() > 0;
  delete_->setEnabled(one);
  prefer_->setEnabled(one);
  move_->setEnabled(one && target);
  merge_->setEnabled(cls && target);
  split_->setEnabled(cls && !selectedMasks().empty() && !newLabel_->text().trimmed().isEmpty());
  preview_->setEnabled(persona);
  applyPrune_->setEnabled(persona);
  undo_->setEnabled(session_->canUndo());
  redo_->setEnabled(session_->canRedo());
  save_->setEnabled(persona && session_->unsaved());
}

void CurationMode::deleteSelectedMask() {
  const int i = selectedMask();
  if (i >= 0) session_->deleteMask(component_, label_, i);
}

void CurationMode::moveSelectedMask() {
  const int i = selectedMask();
  if (i >= 0 && targetBox_->count() > 0)
    session_->moveMask(component_, label_, i, targetBox_->currentText());
}

void CurationMode::mergeSelectedClass() {
  if (targetBox_->count() == 0) return;
  const QString into = targetBox_->currentText();
  if (session_->mergeClasses(component_, label_, into)) selectClass(component_, into);
}

void CurationMode::splitSelectedMasks() {
  const QString label = newLabel_->text().trimmed();
  if (session_->splitClass(component_, label_, selectedMasks(), label)) {
    newLabel_->clear();
    selectClass(component_, label);
  }
}

void CurationMode::markSelectedPreferred() {
  const int i = selectedMask();
  if (i >= 0) session_->markPreferred(component_, label_, i);
}

void CurationMode::previewPruning() {
  pruneList_->clear();
  const auto removed = session_->prunePreview(l3_->value());
  for (const auto& r : removed)
    pruneList_->addItem(
        tr("would remove %1 %2 mask of frame %3: MHD %4 mm to frame %5 < l3 %6 mm")
            .arg(QString::fromStdString(r.component), QString::fromStdString(r.label))
            .arg(r.source.frame)
            .arg(fmt("%.3f", r.distance))
            .arg(r.keptSource.frame)
            .arg(fmt("%.3f", r.l3)));
  if (removed.empty())
    pruneList_->addItem(tr("nothing would be removed at l3 = %1").arg(l3_->value()));
}

void CurationMode::applyPruning() { session_->prune(l3_->value()); }
void CurationMode::undo() { session_->undo(); }
void CurationMode::redo() { session_->redo(); }
void CurationMode::save() { session_->save(); }

}  // namespace studio
