#pragma once
// Runs one long operation at a time on a worker thread with a persona::Progress; reports
// progress and the outcome on the GUI thread. Exceptions become failed(message), never a
// crash; Cancel sets the Progress's flag (the work stops at its next throwIfCancelled()).
#include <QObject>
#include <QString>
#include <any>
#include <atomic>
#include <functional>
#include <memory>

#include "persona/core/progress.h"

class QThread;

namespace studio {

class TaskRunner : public QObject {
  Q_OBJECT
 public:
  using Work = std::function<std::any(const persona::Progress&)>;
  using Done = std::function<void(std::any)>;

  explicit TaskRunner(QObject* parent = nullptr);
  ~TaskRunner() override;

  bool busy() const { return thread_ != nullptr; }
  // False (and nothing started) while another task runs.
  bool start(const QString& title, Work work, Done done);
  void cancel();
  // Blocks until the running task (if any) has finished; for shutdown.
  void wait();

 signals:
  void started(const QString& title);
  void progress(double fraction, const QString& message);
  void finished(const QString& title);
  void failed(const QString& title, const QString& message);
  void cancelled(const QString& title);

 private:
  QThread* thread_ = nullptr;
  std::shared_ptr<std::atomic<bool>> cancel_;
};

}  // namespace studio
