// Python bindings of evaluate.hpp.
#include <pybind11/pybind11.h>

#include <cstdio>
#include <string>
#include <utility>

#include "numpy_convert.hpp"
#include "segstereo/evaluate.hpp"

namespace segstereo::py_bind {

namespace {

// (python key, table label, member): python keys are valid identifiers and
// equal the attribute names; labels are the Middlebury/KITTI column names.
struct Field {
  const char* key;
  const char* label;
  double EvalResult::*member;
};
const Field kFields[] = {
    {"bad0_5", "bad0.5", &EvalResult::bad0_5}, {"bad1_0", "bad1.0", &EvalResult::bad1_0},
    {"bad2_0", "bad2.0", &EvalResult::bad2_0}, {"bad4_0", "bad4.0", &EvalResult::bad4_0},
    {"invalid", "invalid", &EvalResult::invalid}, {"density", "density", &EvalResult::density},
    {"avgerr", "avgerr", &EvalResult::avgerr},   {"rms", "rms", &EvalResult::rms},
    {"a50", "A50", &EvalResult::a50},             {"a90", "A90", &EvalResult::a90},
    {"a95", "A95", &EvalResult::a95},             {"a99", "A99", &EvalResult::a99},
    {"d1", "D1", &EvalResult::d1},
};

py::dict AsDict(const EvalResult& r) {
  py::dict d;
  for (const Field& f : kFields) d[f.key] = r.*f.member;
  d["n"] = r.n;
  d["n_valid"] = r.n_valid;
  return d;
}

py::object GetItem(const EvalResult& r, const std::string& key) {
  for (const Field& f : kFields)
    if (key == f.key || key == f.label) return py::float_(r.*f.member);
  if (key == "n") return py::int_(r.n);
  if (key == "n_valid") return py::int_(r.n_valid);
  throw py::key_error("EvalResult has no metric '" + key +
                      "'; keys: bad0_5 bad1_0 bad2_0 bad4_0 invalid density avgerr rms a50 a90 a95 a99 d1 n "
                      "n_valid (or the labels bad0.5 ... A90 ... D1)");
}

}  // namespace

void BindEvaluate(py::module_& m) {
  py::class_<EvalResult> cls(m, "EvalResult",
                             "Disparity metrics (see docs/METRICS.md). Percentages are of the evaluated pixels.");
  for (const Field& f : kFields) cls.def_readonly(f.key, f.member);
  cls.def_readonly("n", &EvalResult::n, "evaluated pixels")
      .def_readonly("n_valid", &EvalResult::n_valid, "evaluated pixels with a finite prediction")
      .def("as_dict", &AsDict,
           "dict with keys bad0_5 bad1_0 bad2_0 bad4_0 invalid density avgerr rms a50 a90 a95 a99 d1 n n_valid")
      .def("__getitem__", &GetItem, py::arg("key"),
           "r['bad2_0'] or r['bad2.0'] (Middlebury/KITTI labels are accepted too)")
      .def_static("keys", [] {
        py::list k;
        for (const Field& f : kFields) k.append(f.key);
        k.append("n");
        k.append("n_valid");
        return k;
      }, "the as_dict() keys in table order")
      .def_static("label", [](const std::string& key) {
        for (const Field& f : kFields)
          if (key == f.key) return std::string(f.label);
        return key;
      }, py::arg("key"), "the table label of a key, e.g. 'bad2_0' -> 'bad2.0', 'a90' -> 'A90'")
      .def("__repr__", [](const EvalResult& r) {
        char buf[256];
        std::snprintf(buf, sizeof(buf),
                      "EvalResult(n=%lld, bad1.0=%.3f, bad2.0=%.3f, invalid=%.3f, avgerr=%.4f, rms=%.4f, D1=%.3f)",
                      static_cast<long long>(r.n), r.bad1_0, r.bad2_0, r.invalid, r.avgerr, r.rms, r.d1);
        return std::string(buf);
      });

  m.def(
      "evaluate",
      [](const py::handle& disp, const py::handle& gt, const py::handle& mask, double scale,
         bool full_resolution_units) {
        ArrayImage d = ToDisparity(disp, "evaluate: disp");
        ArrayImage g = ToDisparity(gt, "evaluate: gt");
        ArrayImage mk;
        if (!mask.is_none()) mk = ToMask(mask, "evaluate: mask");
        EvalOptions o;
        o.scale = scale;
        o.full_resolution_units = full_resolution_units;
        py::gil_scoped_release release;
        return Evaluate(d.view, g.view, mk.view, o);
      },
      py::arg("disp"), py::arg("gt"), py::arg("mask") = py::none(), py::kw_only(), py::arg("scale") = 1.0,
      py::arg("full_resolution_units") = false,
      "Scores float32 disp against float32 gt (+inf = unknown) over the pixels with finite gt inside mask "
      "(uint8: 255 = evaluate, or bool). With full_resolution_units, errors are multiplied by 1/scale first.");
}

}  // namespace segstereo::py_bind
