#pragma once
// The parts of the extension _sextant (docs/python.md), each binding one area of the library;
// module.cpp makes the module and calls them. numpy arrays cross as copies: (n, d) positions
// in Python are the d x n Configuration of C++ (a column an agent), transposed at the boundary.

#include <pybind11/pybind11.h>

#include <chrono>
#include <functional>

namespace sextant::python {

void bind_formations(pybind11::module_& m);
void bind_runs(pybind11::module_& m);
void bind_agent(pybind11::module_& m);
void bind_plan(pybind11::module_& m);

/// Runs `work` with the GIL released; throws pybind11::error_already_set (KeyboardInterrupt)
/// if a signal handler of Python's raised while `work` ran, as `interrupted` (called with the
/// GIL, every `poll`) reports to `work`. For work that cannot stop early, see run_released.
class SignalWatch {
 public:
  explicit SignalWatch(std::chrono::milliseconds poll = std::chrono::milliseconds(50))
      : poll_(poll), next_(std::chrono::steady_clock::now() + poll) {}
  /// True once Python has a pending exception from a signal (Ctrl-C): `work` should stop.
  /// Cheap between polls (a clock read); takes the GIL at each poll.
  bool interrupted();
  /// Throws the pending exception, if any (with the GIL held again).
  void rethrow() const;

 private:
  std::chrono::milliseconds poll_;
  std::chrono::steady_clock::time_point next_;
  bool interrupted_ = false;
};

/// Runs `work` on a worker thread with the GIL released while this thread waits for it,
/// checking Python's signals: Ctrl-C raises KeyboardInterrupt at once (the worker finishes its
/// computation in the background, its result dropped). For one long computation that has no
/// place to stop (the rigidity analysis).
void run_released(const std::function<void()>& work);

}  // namespace sextant::python
