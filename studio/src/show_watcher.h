#pragma once
// Calls a function when the watched widget (a mode's page) is shown (true) or hidden (false):
// `page->installEventFilter(new ShowWatcher(owner, f))`.
#include <QEvent>
#include <QObject>
#include <functional>
#include <utility>

namespace studio {

class ShowWatcher : public QObject {
 public:
  ShowWatcher(QObject* parent, std::function<void(bool)> f) : QObject(parent), f_(std::move(f)) {}
  bool eventFilter(QObject*, QEvent* e) override {
    if (e->type() == QEvent::Show) f_(true);
    if (e->type() == QEvent::Hide) f_(false);
    return false;
  }

 private:
  std::function<void(bool)> f_;
};

}  // namespace studio
