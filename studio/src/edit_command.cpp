#include "edit_command.h"

#include <QUndoGroup>
#include <QUndoStack>

#include "persona/workspace/scan_view.h"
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
    : QObject(parent),
      session_(session),
      group_(new QUndoGroup(this)),
      idle_(new QUndoStack(this)) {
  group_->addStack(idle_);
  group_->setActiveStack(idle_);
  connect(session, &ReviewSession::editCommitted, this,
          [this](qint64 id, const QString& text, const QString& scan) {
            stackOf(scan)->push(new EditCommand(this, id, text));
          });
  connect(session, &ReviewSession::undoLogReset, this, &UndoHistory::rebuild);
  connect(session, &ReviewSession::scanChanged, this, &UndoHistory::followScan);
  rebuild();
}

QUndoStack* UndoHistory::stack() const {
  return group_->activeStack() ? group_->activeStack() : idle_;
}

QUndoStack* UndoHistory::stackOf(const QString& scan) {
  auto& stack = stacks_[scan];
  if (!stack) {
    stack = new QUndoStack(this);
    group_->addStack(stack);
  }
  return stack;
}

void UndoHistory::followScan() {
  const persona::ScanView* scan = session_->scan();
  group_->setActiveStack(scan ? stackOf(QString::fromStdString(scan->files.id.stem())) : idle_);
}

void UndoHistory::clear() {
  replaying_ = true;
  group_->setActiveStack(idle_);
  for (auto& [scan, stack] : stacks_) delete stack;
  stacks_.clear();
  replaying_ = false;
}

void UndoHistory::rebuild() {
  clear();
  replaying_ = true;
  const auto done = session_->undoEntries();
  const auto redo = session_->redoEntries();
  for (const auto& e : done) stackOf(e.scan)->push(new EditCommand(this, e.id, e.text));
  for (const auto& e : redo) stackOf(e.scan)->push(new EditCommand(this, e.id, e.text));
  for (const auto& e : redo) stackOf(e.scan)->undo();
  replaying_ = false;
  followScan();
}

}  // namespace studio
