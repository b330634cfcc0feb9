// segstereo._core: one Bind* function per C++ module, each in its own file.
#include <pybind11/pybind11.h>

#include "numpy_convert.hpp"

namespace py = pybind11;

namespace segstereo::py_bind {
void BindSegment(py::module_& m);
}

PYBIND11_MODULE(_core, m) {
  m.doc() = "segstereo native core (C++). Use the segstereo package, not this module directly.";
  segstereo::py_bind::RegisterExceptions(m);
  segstereo::py_bind::BindSegment(m);
}
