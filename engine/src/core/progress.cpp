#include "persona/core/progress.h"

#include <algorithm>

#include "persona/core/error.h"

namespace persona {

Progress::Progress(Callback callback, std::shared_ptr<std::atomic<bool>> cancel)
    : callback_(callback ? std::make_shared<Callback>(std::move(callback)) : nullptr),
      cancel_(std::move(cancel)) {}

void Progress::report(double fraction, const std::string& message) const {
  if (!callback_) return;
  fraction = std::clamp(fraction, 0.0, 1.0);
  (*callback_)(begin_ + (end_ - begin_) * fraction, message);
}

void Progress::throwIfCancelled() const {
  if (cancelled()) throw Cancelled();
}

Progress Progress::sub(double begin, double end) const {
  Progress p = *this;
  p.begin_ = begin_ + (end_ - begin_) * std::clamp(begin, 0.0, 1.0);
  p.end_ = begin_ + (end_ - begin_) * std::clamp(end, 0.0, 1.0);
  return p;
}

}  // namespace persona
