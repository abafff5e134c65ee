// Progress reporting and cancellation for long work (decode, detect, track, process).
//
// A stage takes a `const Progress&`; it calls `report(done, total)` now and then and
// `checkCancelled()` at safe points. The studio shows a progress bar with a Cancel button; the
// command line shows a progress line. Both callbacks are optional.
#pragma once

#include <atomic>
#include <cstdint>
#include <functional>
#include <string>

#include "ilme/model/status.hpp"

namespace ilme {

struct Progress {
  // Called with the work done so far and the total (total may be 0 when unknown) and a short label
  // such as "detect". May be called from a worker thread; keep it cheap.
  std::function<void(std::int64_t done, std::int64_t total, const std::string& label)> on_progress;
  // Set by the caller (another thread) to ask the work to stop; the work then throws
  // CancelledError and leaves no partial output behind.
  const std::atomic<bool>* cancel = nullptr;

  void report(std::int64_t done, std::int64_t total, const std::string& label) const {
    if (on_progress) on_progress(done, total, label);
  }
  bool cancelled() const { return cancel != nullptr && cancel->load(std::memory_order_relaxed); }
  void checkCancelled() const {
    if (cancelled()) throw CancelledError();
  }
};

}  // namespace ilme
