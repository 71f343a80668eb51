#pragma once
// The "Persona" mode: curating a Persona by hand (README "Persona curation"). The classes per
// component (label, simple/composite, masks, pruned); the selected class's masks as
// thumbnails of their source frames with the mask drawn (decoded in the background,
// ActorFrames); the selected mask in 3D over the standard mask (MaskView) and its source frame
// large; delete, move to a class, merge, split, mark preferred, prune again with another l3
// after seeing what it would remove; undo/redo per Persona (persisted in the workspace) and
// save. Every edit goes through CurationSession, i.e. the engine's applyCuration, as
// `persona curate` does.
#include <QWidget>

class QComboBox;
class QDockWidget;
class QDoubleSpinBox;
class QLabel;
class QLineEdit;
class QListWidget;
class QPushButton;
class QTreeWidget;
class QAction;

namespace studio {

class MainWindow;
class CurationSession;
class ActorFrames;
class MaskView;

class CurationMode : public QObject {
  Q_OBJECT
 public:
  // Builds the page and its docks and adds them to the window's modes ("personaMode").
  explicit CurationMode(MainWindow* window);
  ~CurationMode() override;

  CurationSession* session() const { return session_; }
  ActorFrames* frames() const { return frames_; }
  QWidget* page() const { return page_; }
  QTreeWidget* classTree() const { return classes_; }
  QListWidget* maskList() const { return masks_; }
  QListWidget* pruneList() const { return pruneList_; }
  QListWidget* historyList() const { return history_; }
  MaskView* maskView() const { return maskView_; }
  QLabel* sourceFrame() const { return source_; }
  QComboBox* personaBox() const { return personaBox_; }
  QComboBox* targetBox() const { return targetBox_; }

  // The selection (component and class label; mask index in the class, -1 none).
  bool selectClass(const QString& component, const QString& label);
  bool selectMask(int index);
  QString selectedComponent() const { return component_; }
  QString selectedClass() const { return label_; }
  int selectedMask() const;
  std::vector<int> selectedMasks() const;

 public slots:
  void deleteSelectedMask();
  void moveSelectedMask();    // to targetBox()'s class
  void mergeSelectedClass();  // into targetBox()'s class
  void splitSelectedMasks();  // into the label typed
  void markSelectedPreferred();
  void previewPruning();
  void applyPruning();
  void undo();
  void redo();
  void save();

 private:
  void workspaceChanged();
  void personaChanged();
  void rebuildClasses();
  void rebuildMasks();
  void showMask();
  void updateThumbnail(int frame);
  void updateActions();
  QImage drawMask(const QImage& image, int maskIndex, bool large) const;

  MainWindow* window_;
  CurationSession* session_;
  ActorFrames* frames_;
  QWidget* page_ = nullptr;
  QDockWidget *classesDock_ = nullptr, *editDock_ = nullptr;
  QComboBox* personaBox_ = nullptr;
  QTreeWidget* classes_ = nullptr;
  QListWidget* masks_ = nullptr;
  QLabel* source_ = nullptr;
  QLabel* status_ = nullptr;
  MaskView* maskView_ = nullptr;
  QComboBox* targetBox_ = nullptr;
  QLineEdit* newLabel_ = nullptr;
  QDoubleSpinBox* l3_ = nullptr;
  QListWidget* pruneList_ = nullptr;
  QListWidget* history_ = nullptr;
  QPushButton *delete_ = nullptr, *move_ = nullptr, *merge_ = nullptr, *split_ = nullptr,
              *prefer_ = nullptr, *preview_ = nullptr, *applyPrune_ = nullptr, *undo_ = nullptr,
              *redo_ = nullptr, *save_ = nullptr;
  QString component_, label_;
  bool rebuilding_ = false;
};

}  // namespace studio
