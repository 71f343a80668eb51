#pragma once
// One workspace edit on the QUndoStack. The edit is already committed when the command is
// pushed, so the first redo() does nothing; later undo()/redo() replay the workspace's own
// persisted undo log through the session.
#include <QUndoCommand>
#include <cstdint>

namespace studio {

class ReviewSession;

class EditCommand : public QUndoCommand {
 public:
  EditCommand(ReviewSession* session, std::int64_t editId, const QString& text);
  void undo() override;
  void redo() override;
  std::int64_t editId() const { return id_; }

 private:
  ReviewSession* session_;
  std::int64_t id_;
  bool pushed_ = false;
};

}  // namespace studio
