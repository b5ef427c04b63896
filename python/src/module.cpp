// _sextant: the extension under the `sextant` package (python/sextant/__init__.py).
#include "module.h"

#include <condition_variable>
#include <exception>
#include <memory>
#include <mutex>
#include <thread>

#include "sextant/base/error.h"

namespace py = pybind11;

namespace sextant::python {

bool SignalWatch::interrupted() {
  if (interrupted_) return true;
  const auto now = std::chrono::steady_clock::now();
  if (now < next_) return false;
  next_ = now + poll_;
  py::gil_scoped_acquire gil;
  if (PyErr_CheckSignals() != 0) {
    // The exception (KeyboardInterrupt) stays pending in this thread state until rethrow().
    interrupted_ = true;
  }
  return interrupted_;
}

void SignalWatch::rethrow() const {
  if (interrupted_) throw py::error_already_set();
}

void run_released(const std::function<void()>& work) {
  // Shared with the worker, which may outlive this call (interrupted).
  struct Shared {
    std::mutex mutex;
    std::condition_variable done_cv;
    bool done = false;
    std::exception_ptr error;
    std::function<void()> work;
  };
  auto shared = std::make_shared<Shared>();
  shared->work = work;
  std::thread worker([shared] {
    std::exception_ptr error;
    try {
      shared->work();
    } catch (...) {
      error = std::current_exception();
    }
    std::lock_guard<std::mutex> lock(shared->mutex);
    shared->error = error;
    shared->done = true;
    shared->done_cv.notify_all();
  });
  bool interrupted = false;
  {
    py::gil_scoped_release released;
    std::unique_lock<std::mutex> lock(shared->mutex);
    while (!shared->done) {
      shared->done_cv.wait_for(lock, std::chrono::milliseconds(50));
      if (shared->done) break;
      lock.unlock();
      {
        py::gil_scoped_acquire gil;
        interrupted = PyErr_CheckSignals() != 0;
      }
      lock.lock();
      if (interrupted) break;
    }
  }
  if (interrupted) {
    worker.detach();  // its result is dropped; `shared` keeps what it uses alive
    throw py::error_already_set();
  }
  worker.join();
  if (shared->error) std::rethrow_exception(shared->error);
}

}  // namespace sextant::python

PYBIND11_MODULE(_sextant, m) {
  m.doc() = "Sextant's C++ library for Python (docs/python.md); use the `sextant` package.";
  // Bad input of any kind, with the CLI's message naming the file, the field and the value; a
  // ValueError to Python.
  py::register_exception<sextant::InputError>(m, "InputError", PyExc_ValueError);
  sextant::python::bind_formations(m);
  sextant::python::bind_runs(m);
#ifdef SEXTANT_HAVE_DDS
  sextant::python::bind_agent(m);
  sextant::python::bind_plan(m);
  m.attr("have_agent") = true;
#else
  m.attr("have_agent") = false;
#endif
}
