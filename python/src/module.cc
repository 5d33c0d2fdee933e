// The compiled part of the Python package `regard` (python/regard/__init__.py is its face).
#include "bindings.h"

PYBIND11_MODULE(_regard, m) {
  m.doc() = "regard's C++ library; use the package `regard`, which wraps it in numpy and pandas.";
  m.attr("__version__") = REGARD_VERSION;
  regard::python::RegisterErrors(m);
  regard::python::BindRecording(m);
  regard::python::BindEvents(m);
  regard::python::BindScene(m);
  regard::python::BindStudy(m);
}
