#pragma once
// Runs fn(i) for i in [0, n) on worker threads (TBB). Batch work catches its per-item
// errors inside fn; an exception that escapes fn (e.g. Cancelled) stops the loop and is
// rethrown to the caller.
#include <cstddef>
#include <functional>

namespace persona {

// threads == 0: one per hardware core.
void parallelFor(std::size_t n, const std::function<void(std::size_t)>& fn, unsigned threads = 0);
unsigned defaultThreadCount();

}  // namespace persona
