#include "edit_command.h"

#include <QUndoStack>

#include "review_session.h"

namespace studio {

EditCommand::EditCommand(UndoHistory* history, std::int64_t editId, const QString& text)
    : QUndoCommand(text), history_(history), id_(editId) {}

void EditCommand::undo() {
  if (!history_->replaying()) history_->session()->undoEdit(id_);
}

void EditCommand::redo() {
  if (!pushed_) {
    pushed_ = true;  // QUndoStack::push() calls redo(): the edit is committed already
    return;
  }
  if (!history_->replaying()) history_->session()->redoEdit(id_);
}

UndoHistory::UndoHistory(ReviewSession* session, QObject* parent)
    : QObject(parent), session_(session), stack_(new QUndoStack(this)) {
  connect(session, &ReviewSession::editCommitted, this, [this](qint64 id, const QString& text) {
    stack_->push(new EditCommand(this, id, text));
  });
  connect(session, &ReviewSession::undoLogReset, this, &UndoHistory::rebuild);
  rebuild();
}

void UndoHistory::rebuild() {
  replaying_ = true;
  stack_->clear();
  const auto done = session_->undoEntries();
  const auto redo = session_->redoEntries();
  for (const auto& e : done) stack_->push(new EditCommand(this, e.id, e.text));
  for (const auto& e : redo) stack_->push(new EditCommand(this, e.id, e.text));
  for (std::size_t k = 0; k < redo.size(); ++k) stack_->undo();
  replaying_ = false;
}

}  // namespace studio
