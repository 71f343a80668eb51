#include "edit_command.h"

#include "review_session.h"

namespace studio {

EditCommand::EditCommand(ReviewSession* session, std::int64_t editId, const QString& text)
    : QUndoCommand(text), session_(session), id_(editId) {}

void EditCommand::undo() {
  if (!session_->replaying()) session_->undoEdit(id_);
}

void EditCommand::redo() {
  if (!pushed_) {
    pushed_ = true;  // QUndoStack::push() calls redo(): the edit is committed already
    return;
  }
  if (!session_->replaying()) session_->redoEdit(id_);
}

}  // namespace studio
