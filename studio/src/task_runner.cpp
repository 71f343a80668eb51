#include "task_runner.h"

#include <QMetaObject>
#include <QPointer>
#include <QThread>

#include "persona/core/error.h"

namespace studio {

TaskRunner::TaskRunner(QObject* parent) : QObject(parent) {}

TaskRunner::~TaskRunner() {
  cancel();
  wait();
  delete thread_;
}

bool TaskRunner::start(const QString& title, Work work, Done done) {
  if (busy()) return false;
  cancel_ = std::make_shared<std::atomic<bool>>(false);
  QPointer<TaskRunner> self(this);
  persona::Progress progress(
      [self](double f, const std::string& m) {
        const QString msg = QString::fromStdString(m);
        QMetaObject::invokeMethod(
            self,
            [self, f, msg] {
              if (self) emit self->progress(f, msg);
            },
            Qt::QueuedConnection);
      },
      cancel_);
  // The outcome lives on the heap until the GUI thread has seen it.
  struct Outcome {
    std::any value;
    QString error;
    bool cancelled = false;
  };
  auto outcome = std::make_shared<Outcome>();
  thread_ = QThread::create([work = std::move(work), progress, outcome] {
    try {
      outcome->value = work(progress);
    } catch (const persona::Cancelled&) {
      outcome->cancelled = true;
    } catch (const std::exception& e) {
      outcome->error = QString::fromUtf8(e.what());
    } catch (...) {
      outcome->error = QStringLiteral("unknown error");
    }
  });
  connect(thread_, &QThread::finished, this, [this, title, outcome, done = std::move(done)] {
    thread_->deleteLater();
    thread_ = nullptr;
    if (outcome->cancelled) {
      emit cancelled(title);
    } else if (!outcome->error.isEmpty()) {
      emit failed(title, outcome->error);
    } else {
      try {
        if (done) done(std::move(outcome->value));
        emit finished(title);
      } catch (const std::exception& e) {
        emit failed(title, QString::fromUtf8(e.what()));
      }
    }
  });
  emit started(title);
  thread_->start();
  return true;
}

void TaskRunner::cancel() {
  if (cancel_) cancel_->store(true);
}

void TaskRunner::wait() {
  if (thread_) thread_->wait();
}

}  // namespace studio
