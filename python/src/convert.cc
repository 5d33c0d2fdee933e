#include "convert.h"

#include <array>
#include <chrono>
#include <mutex>
#include <optional>

namespace regard::python {
namespace {

// The Python exception type of each StatusCode (index: the code), filled by RegisterErrors.
std::array<PyObject*, 7> g_errors{};

}  // namespace

void RegisterErrors(py::module_& m) {
  static py::exception<StatusError> base(m, "Error");
  base.doc() =
      "A regard operation failed; the message names the file, the line or key, and what was expected.";
  g_errors.fill(base.ptr());
  // (code, name, Python base beside regard.Error, doc)
  struct Kind {
    StatusCode code;
    const char* name;
    PyObject* also;
    const char* doc;
  };
  const Kind kinds[] = {
      {StatusCode::kInvalidArgument, "InvalidArgumentError", PyExc_ValueError,
       "An option or parameter breaks a documented rule."},
      {StatusCode::kNotFound, "NotFoundError", PyExc_LookupError,
       "A file, column or key that must exist does not."},
      {StatusCode::kParseError, "ParseError", PyExc_ValueError,
       "A file's content is not what its format promises."},
      {StatusCode::kIoError, "IoError", PyExc_OSError, "The operating system failed to read or write."},
      {StatusCode::kUnsupported, "UnsupportedError", PyExc_NotImplementedError,
       "Valid input that regard does not handle (yet)."},
      {StatusCode::kInternal, "InternalError", PyExc_RuntimeError, "A library regard uses failed."},
  };
  for (const Kind& k : kinds) {
    py::tuple bases = py::make_tuple(base, py::handle(k.also));
    const std::string qualified = std::string("regard.") + k.name;
    PyObject* type = PyErr_NewExceptionWithDoc(qualified.c_str(), k.doc, bases.ptr(), nullptr);
    if (!type) throw py::error_already_set();
    m.add_object(k.name, py::handle(type));
    g_errors[static_cast<std::size_t>(k.code)] = type;
  }
  py::register_exception_translator([](std::exception_ptr p) {
    try {
      if (p) std::rethrow_exception(p);
    } catch (const StatusError& e) {
      const auto code = static_cast<std::size_t>(e.status.code());
      PyErr_SetString(code < g_errors.size() ? g_errors[code] : g_errors[0], e.status.message().c_str());
    }
  });
}

void Progress::Add(const std::string& stage, double delta, double total) {
  if (!active()) return;
  double done = 0;
  {
    std::lock_guard<std::mutex> lock(mu_);
    done = count_ += delta;
  }
  (*this)(stage, done, total);
}

void Progress::operator()(const std::string& stage, double done, double total) {
  if (!active()) return;
  std::lock_guard<std::mutex> lock(mu_);
  py::gil_scoped_acquire gil;
  if (done < reported_) return;  // a count overtaken by a later one from another thread
  // At most 20 calls a second (each takes the GIL from the workers), and always the last.
  const auto now = std::chrono::steady_clock::now();
  if (done < total && reported_ > 0 && now - last_call_ < std::chrono::milliseconds(50)) return;
  last_call_ = now;
  reported_ = done;
  if (failed_) return;
  try {
    callback_(stage, done, total);
    if (PyErr_CheckSignals() != 0) throw py::error_already_set();
  } catch (py::error_already_set& e) {
    failed_ = true;
    error_ = py::reinterpret_borrow<py::object>(e.value());
    if (!error_) error_ = py::reinterpret_borrow<py::object>(e.type());
  }
}

void Progress::Rethrow() {
  if (!failed_) return;
  failed_ = false;
  PyErr_SetObject(reinterpret_cast<PyObject*>(Py_TYPE(error_.ptr())), error_.ptr());
  error_ = py::object();
  throw py::error_already_set();
}

}  // namespace regard::python
