// The Python module's pieces (python/*.cpp), shared between its files.
#pragma once

#include <pybind11/pybind11.h>

#include <drape/scene.h>

#include <string>
#include <vector>

namespace drape::python {

// drape.Error's subclasses, made in the module's init: scene and override errors (a
// ValueError), blow-ups (a RuntimeError) and file errors (an OSError).
void register_errors(pybind11::module_& m);
// drape.Simulation.
void bind_simulation(pybind11::module_& m);
// The lab's two tests, the material library and the built-in scenes.
void bind_library(pybind11::module_& m);

// `--set` overrides from "key.path=value" texts (drape/__init__.py writes the values as TOML).
std::vector<Override> overrides_from(const std::vector<std::string>& sets);

}  // namespace drape::python
