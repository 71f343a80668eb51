#pragma once
// The Preview mode (ModeTabs): the user's frame with landmarks and classes, the actor frame
// the Persona chose (class and MHD) and the avatar deformed by the chosen mask (VTK), over a
// timeline with play/pause at the video's rate and frame stepping; docks to choose the
// keyframes to preview and export the preview video, and to see and change the neutral
// frames. The logic is PreviewSession's; this only shows it.
#include <QObject>
#include <QPointer>

class QComboBox;
class QDockWidget;
class QLabel;
class QPushButton;
class QSpinBox;
class QStackedWidget;
class QTimer;
class QToolButton;
class QWidget;

namespace studio {

class MainWindow;
class PreviewSession;
class FramePane;
class AvatarView;
class Timeline;

class PreviewMode : public QObject {
  Q_OBJECT
 public:
  // Builds the page and its docks and adds them to the window's modes.
  explicit PreviewMode(MainWindow* window);

  PreviewSession* session() const { return session_; }
  QWidget* page() const { return page_; }
  FramePane* userPane() const { return user_; }
  FramePane* actorPane() const { return actor_; }
  AvatarView* avatarView() const { return avatar_; }
  Timeline* timeline() const { return timeline_; }
  QComboBox* keyframesBox() const { return keyframes_; }
  QComboBox* driverBox() const { return driver_; }
  // Draws the panes for the current position now (the user frame waits up to 'ms' for the
  // decoder); true when every pane shows this position.
  bool refresh(int ms = 0);
  // Panes drawn so far (each a position shown in all three), for the benchmark.
  long panesDrawn() const { return drawn_; }
  // The export as a dialog would start it (tests call it with a path).
  bool exportTo(const QString& out);
  // The avatar pane: VTK (paused: rotatable) or the engine's software renderer (playing).
  void setSoftwareAvatar(bool on);
  bool softwareAvatar() const;
  FramePane* avatarImagePane() const { return avatarImage_; }

 private:
  void build(MainWindow* window);
  void fillKeyframes();
  void showInputs();
  void showNeutrals();

  PreviewSession* session_;
  QWidget* page_ = nullptr;
  FramePane* user_ = nullptr;
  FramePane* actor_ = nullptr;
  AvatarView* avatar_ = nullptr;
  FramePane* avatarImage_ = nullptr;
  QStackedWidget* avatarStack_ = nullptr;
  Timeline* timeline_ = nullptr;
  QComboBox* keyframes_ = nullptr;
  QComboBox* driver_ = nullptr;
  QLabel* inputs_ = nullptr;
  QLabel* frameLabel_ = nullptr;
  QToolButton* play_ = nullptr;
  QLabel* actorNeutral_ = nullptr;
  QLabel* userNeutral_ = nullptr;
  QLabel* actorNeutralImage_ = nullptr;
  QLabel* userNeutralImage_ = nullptr;
  QSpinBox* neutralFrame_ = nullptr;
  QTimer* poll_ = nullptr;
  int shownUser_ = -1, shownAvatar_ = -1, shownActor_ = -1;
  int shownDriver_ = -1, counted_ = -1;
  long drawn_ = 0;
};

}  // namespace studio
