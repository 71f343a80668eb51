#pragma once
// The widget app's undo stack over the workspace's persisted undo log. ReviewSession (logic
// library, no QtGui) commits each edit and announces it; UndoHistory keeps a QUndoStack of
// EditCommands in step with it, for the Edit menu's actions.
//
// An EditCommand's edit is already committed when it is pushed, so the first redo() does
// nothing; later undo()/redo() replay the workspace's own log through the session.
#include <QObject>
#include <QUndoCommand>
#include <cstdint>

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
  QUndoStack* stack() const { return stack_; }
  ReviewSession* session() const { return session_; }
  // True while the stack is rebuilt from the log (commands then replay nothing).
  bool replaying() const { return replaying_; }

 private:
  void rebuild();

  ReviewSession* session_;
  QUndoStack* stack_;
  bool replaying_ = false;
};

}  // namespace studio
