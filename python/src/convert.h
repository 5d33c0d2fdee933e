// What the Python module's files share: regard's Status as Python exceptions, numpy views of C++
// columns that keep their owner alive, and the GIL released around long calls.
#pragma once

#include <pybind11/functional.h>
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>
#include <pybind11/stl/filesystem.h>

#include <chrono>
#include <cstddef>
#include <functional>
#include <mutex>
#include <string>
#include <vector>

#include "regard/core/status.h"

namespace regard::python {

namespace py = pybind11;

// Registers regard.Error and its subclasses (one per StatusCode) on `m`, and the translator that
// turns a thrown StatusError into them.
void RegisterErrors(py::module_& m);

// A failed Status on its way to Python: raised as the regard.Error subclass of its code, with the
// message regard wrote (the file, the line or key, and what was expected).
struct StatusError {
  Status status;
};
[[noreturn]] inline void Throw(const Status& s) { throw StatusError{s}; }
inline void ThrowIfError(const Status& s) {
  if (!s.ok()) Throw(s);
}
template <class T>
T Take(Result<T>&& r) {
  if (!r.ok()) Throw(r.status());
  return std::move(r).value();
}

// A read-only numpy view of `n` elements of type T starting at `data`, `stride_bytes` apart, kept
// alive by `owner` (the Python object that holds the C++ storage). No copy.
template <class T>
py::array View(const T* data, std::size_t n, std::size_t stride_bytes, py::handle owner) {
  py::array a(py::dtype::of<T>(), {static_cast<py::ssize_t>(n)}, {static_cast<py::ssize_t>(stride_bytes)},
              data, owner);
  py::detail::array_proxy(a.ptr())->flags &= ~py::detail::npy_api::NPY_ARRAY_WRITEABLE_;
  return a;
}
// A numpy array that takes over `v` (values computed here, not views): one-dimensional, or
// row-major `rows` x (size / rows).
template <class T>
py::array_t<T> Owned(std::vector<T>&& v, std::size_t rows = 0) {
  auto* heap = new std::vector<T>(std::move(v));
  py::capsule free_it(heap, [](void* p) { delete static_cast<std::vector<T>*>(p); });
  const auto n = static_cast<py::ssize_t>(heap->size()), item = static_cast<py::ssize_t>(sizeof(T));
  if (rows == 0) return py::array_t<T>({n}, {item}, heap->data(), free_it);
  const auto r = static_cast<py::ssize_t>(rows), cols = n / r;
  return py::array_t<T>({r, cols}, {cols * item, item}, heap->data(), free_it);
}

// A progress callback from Python (None: nothing is called), safe to call from C++ worker threads
// while the GIL is released: each call takes the GIL, and a Python exception raised by the callback
// is kept and raised again once the C++ call returns (Rethrow), so a tqdm bar closed early or a
// KeyboardInterrupt inside it does not tear through C++ frames.
class Progress {
 public:
  explicit Progress(py::object callback) : callback_(std::move(callback)) {}
  bool active() const { return !callback_.is_none(); }
  // Calls callback(stage, done, total); done and total in the stage's own units.
  void operator()(const std::string& stage, double done, double total);
  // Adds `delta` to the stage's count and reports it (for counts from several threads at once).
  void Add(const std::string& stage, double delta, double total);
  // Raises what the callback raised, if it did.
  void Rethrow();

 private:
  py::object callback_;
  std::mutex mu_;  // the threads reporting to this callback, one at a time
  bool failed_ = false;
  double count_ = 0;     // Add's running count
  double reported_ = 0;  // the largest count reported
  std::chrono::steady_clock::time_point last_call_{};
  py::object error_;  // the exception the callback raised
};

}  // namespace regard::python
