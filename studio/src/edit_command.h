#pragma once
// The widget app's undo stacks over the workspace's persisted undo log, which is per scan.
// ReviewSession (logic library, no QtGui) commits each edit and announces it; UndoHistory
// keeps one QUndoStack of EditCommands per scan in step with it, in a QUndoGroup whose active
// stack is the open scan's (an empty one while no scan is open), for the Edit menu's actions.
//
// An EditCommand's edit is already committed when it is pushed, so the first redo() does
// nothing; later undo()/redo() replay the workspace's own log through the session.
#include <QObject>
#include <QUndoCommand>
#include <cstdint>
#include <map>

class QUndoGroup;
class QUndoStack;

namespace studio {

class ReviewSession;
class UndoHistory;

class EditCommand : public QUndoCommand {
 public:
  EditCommand(UndoHistory* history, std::int64_t editId, const QString& text);
  void undo() override;
  void redo() override;
  std::int64_t editId() const { return id_; }

 private:
  UndoHistory* history_;
  std::int64_t id_;
  bool pushed_ = false;
};

class UndoHistory : public QObject {
  Q_OBJECT
 public:
  explicit UndoHistory(ReviewSession* session, QObject* parent = nullptr);
  // The open scan's undo stack (an empty one when no scan is open), and the group of all.
  QUndoStack* stack() const;
  QUndoGroup* group() const { return group_; }
  ReviewSession* session() const { return session_; }
  // True while the stacks are rebuilt from the log (commands then replay nothing).
  bool replaying() const { return replaying_; }

 private:
  void rebuild();
  void clear();
  void followScan();
  QUndoStack* stackOf(const QString& scan);

  ReviewSession* session_;
  QUndoGroup* group_;
  QUndoStack* idle_;  // active while no scan is open
  std::map<QString, QUndoStack*> stacks_;
  bool replaying_ = false;
};

}  // namespace studio
