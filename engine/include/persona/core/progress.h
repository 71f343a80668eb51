#pragma once
// Progress reporting and cancellation for long work. A Progress is cheap to copy;
// sub() maps [0,1] of a sub-task into a range of the parent. report() may be called
// from worker threads: the callback must be thread-safe.
#include <atomic>
#include <functional>
#include <memory>
#include <string>

namespace persona {

class Progress {
 public:
  using Callback = std::function<void(double fraction, const std::string& message)>;

  Progress() = default;
  explicit Progress(Callback callback, std::shared_ptr<std::atomic<bool>> cancel = nullptr);

  // fraction in [0,1] of this (sub-)task.
  void report(double fraction, const std::string& message = {}) const;
  bool cancelled() const { return cancel_ && cancel_->load(std::memory_order_relaxed); }
  // Throws persona::Cancelled when the user asked to stop.
  void throwIfCancelled() const;
  Progress sub(double begin, double end) const;

  std::shared_ptr<std::atomic<bool>> cancelFlag() const { return cancel_; }

 private:
  std::shared_ptr<Callback> callback_;
  std::shared_ptr<std::atomic<bool>> cancel_;
  double begin_ = 0.0;
  double end_ = 1.0;
};

}  // namespace persona
