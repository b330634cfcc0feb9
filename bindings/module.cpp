// segstereo._core: one Bind* function per C++ module, each in its own file.
#include <pybind11/pybind11.h>

#include "numpy_convert.hpp"

namespace py = pybind11;

namespace segstereo::py_bind {
void BindIo(py::module_& m);
void BindEvaluate(py::module_& m);
void BindSgbm(py::module_& m);
void BindSegment(py::module_& m);
void BindMatch(py::module_& m);
void BindSynth(py::module_& m);
void BindResize(py::module_& m);
#ifdef SEGSTEREO_HAVE_HDL
void BindHw(py::module_& m);
#endif
}  // namespace segstereo::py_bind

PYBIND11_MODULE(_core, m) {
  m.doc() = "segstereo native core (C++). Use the segstereo package, not this module directly.";
  segstereo::py_bind::RegisterExceptions(m);
  segstereo::py_bind::BindIo(m);
  segstereo::py_bind::BindEvaluate(m);
  segstereo::py_bind::BindSgbm(m);
  segstereo::py_bind::BindSegment(m);  // before BindMatch: MatcherOptions holds SegmenterOptions
  segstereo::py_bind::BindMatch(m);
  segstereo::py_bind::BindSynth(m);
  segstereo::py_bind::BindResize(m);
#ifdef SEGSTEREO_HAVE_HDL
  segstereo::py_bind::BindHw(m);  // after BindSegment: HwOptions holds SegmenterOptions
#endif
}
