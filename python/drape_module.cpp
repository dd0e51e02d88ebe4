// drape._drape: the extension behind the Python package drape (python/drape/__init__.py). The
// library's errors become Python exceptions here, with the CLI's message (file:line:column and
// the key) as their text.
#include "sim_binding.h"

#include <drape/error.h>

namespace py = pybind11;

namespace drape::python {

std::vector<Override> overrides_from(const std::vector<std::string>& sets) {
  std::vector<Override> out;
  out.reserve(sets.size());
  for (const std::string& s : sets) out.push_back(parse_override(s));
  return out;
}

void register_errors(py::module_& m) {
  // drape.Error is the base of all three, so `except drape.Error` catches any of them.
  static py::exception<Error> base(m, "Error", PyExc_Exception);
  static py::handle scene = PyErr_NewException(
      "drape.SceneError", py::make_tuple(base, py::handle(PyExc_ValueError)).ptr(), nullptr);
  static py::handle blow_up = PyErr_NewException(
      "drape.BlowUpError", py::make_tuple(base, py::handle(PyExc_RuntimeError)).ptr(), nullptr);
  static py::handle io = PyErr_NewException(
      "drape.FileError", py::make_tuple(base, py::handle(PyExc_OSError)).ptr(), nullptr);
  m.attr("SceneError") = scene;
  m.attr("BlowUpError") = blow_up;
  m.attr("FileError") = io;
  py::register_exception_translator([](std::exception_ptr p) {
    try {
      if (p) std::rethrow_exception(p);
    } catch (const Error& e) {
      const py::handle type = e.kind() == ErrorKind::kInput    ? scene
                              : e.kind() == ErrorKind::kBlowUp ? blow_up
                                                               : io;
      PyErr_SetString(type.ptr(), e.what());
    }
  });
}

}  // namespace drape::python

PYBIND11_MODULE(_drape, m) {
  m.doc() = "drape, a cloth simulator: the C++ library's Simulation, lab and libraries";
  drape::python::register_errors(m);
  drape::python::bind_simulation(m);
  drape::python::bind_library(m);
}
